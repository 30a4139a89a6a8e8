//! `BehaviourModel::predict` does not allocate: the `learned` agent calls it per unit per
//! frame. Counted with a global allocator wrapper (its own test binary, one test).

use qsrmicro::learn::lbo::{
    LearnerParams, Observed, SearchConfig, UnitHistory, build_model, search, toy_world,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn predict_does_not_allocate() {
    let dir = std::env::temp_dir().join(format!("qsrmicro-alloc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("toy.jsonl");
    toy_world::write_trace(&p, 6, 3, 250).unwrap();
    let o = Observed::from_traces(&[&p]).unwrap();
    let vocab = o.vocab(&Default::default());
    for learner in ["c45", "nb", "knn"] {
        let cfg = SearchConfig {
            learner: learner.into(),
            iterations: 4,
            folds: 2,
            inner: 4,
            ..SearchConfig::default()
        };
        assert!(LearnerParams::default_for(learner).is_some());
        let res = search(&o, &vocab, &cfg).unwrap();
        let m = build_model(&o, &res, &o.rows(0), 4).unwrap();
        let mut s = m.scratch();
        let mut h = UnitHistory::default();
        let views: Vec<_> = o.samples.iter().take(300).map(|x| x.view).collect();
        let before = ALLOCS.load(Ordering::Relaxed);
        let mut n = 0u32;
        for v in &views {
            h.push(*v);
            let (a, c) = m.predict(&h, &mut s);
            std::hint::black_box(a);
            n += (c > 0.0) as u32;
        }
        let after = ALLOCS.load(Ordering::Relaxed);
        assert_eq!(after - before, 0, "{learner}: predict allocated");
        assert_eq!(n, 300);
    }
}
