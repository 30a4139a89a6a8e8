//! Diagnostic: among samples with no enemy in sight and the unit standing still, the
//! action kinds by the team-shields value and the RCC5 relation with the goal region.
use qsrmicro::learn::lbo::features::StateSpec;
use qsrmicro::learn::lbo::observed::Observed;
use qsrmicro::qsr::PerspectiveBuf;
use std::collections::BTreeMap;

fn main() -> anyhow::Result<()> {
    let path = std::env::args().nth(1).expect("trace");
    let data = Observed::from_traces(&[path])?;
    let mut spec = StateSpec {
        regions: data.regions().to_vec(),
        ..StateSpec::default()
    };
    spec.qsr.calculi.shields = true;
    spec.qsr.calculi.regions = true;
    let l = spec.layout();
    let idx = |n: &str| l.names.iter().position(|x| x == n).expect(n);
    let (e0, mo, ts, os) = (
        idx("enemy0.star"),
        idx("own.motion"),
        idx("team.shields"),
        idx("region.p0_goal.rcc5"),
    );
    let mut buf = PerspectiveBuf::default();
    let mut counts: BTreeMap<(String, String, String), usize> = BTreeMap::new();
    for s in &data.samples {
        let Some(a) = &s.action else { continue };
        s.view.perspective(&spec.qsr, &spec.regions, &mut buf);
        let q = &buf.qsr;
        if l.value_names[e0][q[e0] as usize] != "empty"
            || l.value_names[mo][q[mo] as usize] != "same"
        {
            continue;
        }
        *counts
            .entry((
                format!("{:?}", a.kind),
                l.value_names[ts][q[ts] as usize].clone(),
                l.value_names[os][q[os] as usize].clone(),
            ))
            .or_default() += 1;
    }
    for (k, v) in counts {
        println!("{k:?} {v}");
    }
    Ok(())
}
