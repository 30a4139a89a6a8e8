//! The oracle agent (the expert seen through the action QSRs): every command it realises
//! has the QSR it meant, or lies at the CN distance it reports; it plays deterministically.

use qsrmicro::act::cn::{action_tuple, attack_metric, move_metric};
use qsrmicro::agents::by_name;
use qsrmicro::agents::oracle::{Oracle, default_spec};
use qsrmicro::game::Command;
use qsrmicro::learn::lbo::ActionKind;
use qsrmicro::run::Recorder;
use qsrmicro::run::run_episode;
use qsrmicro::sim::Scenario;
use std::path::Path;

fn map(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("maps")
        .join(name)
}

fn round_trip(map_name: &str, seed: u64) {
    let s = Scenario::load(&map(map_name)).unwrap();
    let spec = default_spec();
    let mut oracle = Oracle::new("oracle", spec.clone()).with_log();
    let mut opponent = by_name(s.opponent()).unwrap();
    let frames = {
        let mut rec = Recorder::new(&mut oracle);
        run_episode(&s, [&mut rec, opponent.as_mut()], seed);
        rec.take_frames()
    };
    let log = oracle.log();
    assert!(log.len() > 20, "{map_name}: only {} decisions", log.len());
    let (mut exact, mut moves, mut attacks) = (0, 0, 0);
    for d in log {
        let f = frames
            .iter()
            .find(|f| f.obs.frame == d.frame)
            .expect("the frame of a decision was recorded");
        let me = f
            .obs
            .own_unit(d.command.unit())
            .expect("commanded unit is ours");
        // The QSR of the realised command, computed afresh from the observation.
        let (got, metric) = match d.command {
            Command::Move { x, y, .. } if d.want.kind == ActionKind::Attack => {
                // A running Vulture steered onto the target it does not face yet.
                attacks += 1;
                let t = f
                    .obs
                    .enemies
                    .iter()
                    .find(|e| (e.x, e.y) == (x, y))
                    .expect("a steer moves onto the matched enemy");
                (spec.target_label(&f.obs, me, t), attack_metric(&spec))
            }
            Command::Move { x, y, .. } => {
                moves += 1;
                assert_eq!(d.want.kind, ActionKind::Move);
                (spec.point_label(&f.obs, me, x, y), move_metric(&spec))
            }
            Command::Attack { target, .. } => {
                attacks += 1;
                assert_eq!(d.want.kind, ActionKind::Attack);
                let t = f.obs.enemy(target).expect("the target is in sight");
                (spec.target_label(&f.obs, me, t), attack_metric(&spec))
            }
            Command::Stop { .. } => {
                assert_eq!(d.want.kind, ActionKind::Idle);
                assert_eq!(d.distance, 0);
                continue;
            }
            Command::AttackMove { .. } => panic!("the expert never attack-moves"),
            Command::Hold { .. } | Command::Patrol { .. } => {
                panic!("the oracle realises no hold or patrol")
            }
        };
        let dist = metric.distance(&action_tuple(&d.want), &action_tuple(&got));
        assert_eq!(
            dist, d.distance,
            "{map_name} frame {}: wanted {:?}, realised {:?}",
            d.frame, d.want, got
        );
        if dist == 0 {
            assert_eq!(got, d.want);
            exact += 1;
        }
    }
    assert!(
        moves > 0 && attacks > 0,
        "{map_name}: {moves} moves, {attacks} attacks"
    );
    // The realisation is nearly always exact on these maps.
    assert!(
        exact * 10 >= log.len() * 9,
        "{map_name}: {exact} of {} exact",
        log.len()
    );
}

#[test]
fn realised_commands_have_the_qsr_the_oracle_meant() {
    round_trip("kiting.json", 3);
    round_trip("dragoons_vs_hydralisks.json", 4);
}

#[test]
fn the_oracle_is_deterministic_and_never_cancels_a_shot() {
    let s = Scenario::load(&map("dragoons_vs_hydralisks.json")).unwrap();
    let play = |seed| {
        let mut a = by_name("oracle").unwrap();
        let mut b = by_name(s.opponent()).unwrap();
        let r = run_episode(&s, [a.as_mut(), b.as_mut()], seed);
        (r, a.counters())
    };
    let (r1, c1) = play(9);
    let (r2, c2) = play(9);
    assert_eq!(r1, r2);
    assert_eq!(c1, c2);
    let get = |k: &str| c1.iter().find(|c| c.0 == k).map(|c| c.1).unwrap();
    assert!(get("decisions") > 0);
    assert_eq!(get("cancelled_shots"), 0, "{c1:?}");
    // Without the guards the same realisation does cancel shots.
    let mut raw = by_name("oracle?raw=1").unwrap();
    let mut b = by_name(s.opponent()).unwrap();
    let mut total = 0;
    for seed in [9, 10, 11] {
        run_episode(&s, [raw.as_mut(), b.as_mut()], seed);
        total += raw
            .counters()
            .iter()
            .find(|c| c.0 == "cancelled_shots")
            .unwrap()
            .1;
    }
    assert!(total > 0, "the raw realisation never cancelled a shot");
    assert!(by_name("oracle:").is_err());
    assert!(
        by_name("oracle?guard=2")
            .err()
            .unwrap()
            .to_string()
            .contains("guard")
    );
}

/// Mean score of agent `spec` over `episodes` benchmark episodes of `map_name` (seed 1001).
fn score(map_name: &str, spec: &str, episodes: u32) -> f64 {
    use qsrmicro::bench::{BenchOptions, run_agent};
    let s = Scenario::load(&map(map_name)).unwrap();
    let opts = BenchOptions {
        episodes,
        seed: 1001,
        progress: false,
        parallel: true,
        clock: qsrmicro::agents::timed::DecisionClock::Wall,
    };
    let stop = std::sync::atomic::AtomicBool::new(false);
    run_agent(&s, spec, &opts, &stop).unwrap().0.score_mean
}

#[test]
fn the_action_qsrs_can_express_the_expert_on_2v3_and_kiting() {
    // A perfect model loses nothing to the QSR → command step when its attack orders are
    // given again to a Dragoon still walking into its shot (BW runs an order only every
    // 9th frame, a new one at once): with the nudge the oracle wins as the expert does.
    let nudged = score("dragoons_vs_hydralisks.json", "oracle", 20);
    let plain = score("dragoons_vs_hydralisks.json", "oracle?nudge=0", 20);
    assert!(nudged >= 0.9, "oracle wins {nudged} of 2v3 fights");
    assert!(
        nudged >= plain + 0.3,
        "the nudge is what wins: {nudged} with it, {plain} without"
    );
    // Kiting: a Vulture fires only facing its target and slides to a halt on an attack
    // order, so a predicted attack on one it does not face is steered onto it (`steer`),
    // and 8 star sectors (45°) bend its run too coarsely; with 16 the oracle matches the
    // expert.
    let expert = score("kiting.json", "expert", 10);
    let fine = score("kiting.json", "oracle?sectors=16", 10);
    let coarse = score("kiting.json", "oracle", 10);
    let unsteered = score("kiting.json", "oracle?steer=0", 10);
    assert!(
        fine >= 0.9 * expert,
        "16 sectors: {fine} kills against the expert's {expert}"
    );
    assert!(
        coarse < fine,
        "8 sectors lose a share: {coarse} against {fine}"
    );
    assert!(
        unsteered < 0.95 * coarse,
        "steering is worth kills: {unsteered} without, {coarse} with"
    );
    assert!(
        by_name("oracle?sectors=20")
            .err()
            .unwrap()
            .to_string()
            .contains("action sectors = 20")
    );
}
