//! Fairness: the same agent on both sides of a mirrored fight wins about half of it.
//!
//! The maps here mirror player 0's Dragoons about the map's centre (x → width − x, the
//! point the builtin agent walks to while it sees no enemy), with the headings mirrored
//! too (player 0 starts facing east, player 1 west). Builtin plays both sides; player 0's
//! wins among the decided fights must lie within three standard deviations of a fair
//! coin's (the 99.7 % interval: with six layouts checked, a fair emulator passes all six
//! 98 % of the time, where 95 % intervals would pass all six only 74 % of the time). The
//! units are placed side by side (player 0's slots first) or alternating (each unit's
//! mirror image in the next slot), as the update order goes through the slots.

use qsrmicro::agents::builtin::Builtin;
use qsrmicro::run::run_nth_episode;
use qsrmicro::sim::Scenario;

const WIDTH: i32 = 1536;
const HEIGHT: i32 = 800;

/// `n` Dragoons a side in rows of up to 10 (40 px apart, centred on the map's middle
/// row), the fronts 582 px apart, player 1 the mirror image of player 0; `fog`: both
/// sides see only what their units see, else both see everything; `alternate`: the
/// slots alternate between the sides (placed by a frame-0 trigger), else player 0's come
/// first.
fn mirrored(n: usize, fog: bool, alternate: bool) -> Scenario {
    let rows = n.min(10);
    let cols = n.div_ceil(rows) as i32;
    let span = (rows as i32 - 1) * 40;
    let p0: Vec<(i32, i32)> = (0..n)
        .map(|k| {
            let (c, r) = ((k / rows) as i32, (k % rows) as i32);
            (477 - (cols - 1 - c) * 40, (HEIGHT - span) / 2 + r * 40)
        })
        .collect();
    let p1: Vec<(i32, i32)> = p0.iter().map(|&(x, y)| (WIDTH - x, y)).collect();
    let unit = |p: Option<u8>, (x, y): (i32, i32)| {
        let player = p.map_or(String::new(), |p| format!(r#""player": {p}, "#));
        format!(r#"{{{player}"type": "Protoss_Dragoon", "x": {x}, "y": {y}}}"#)
    };
    let side = |s: &[(i32, i32)]| s.iter().map(|&at| unit(None, at)).collect::<Vec<_>>();
    let (units, spawn) = if alternate {
        let both = p0.iter().zip(&p1);
        let spawn = both.flat_map(|(&a, &b)| [unit(Some(0), a), unit(Some(1), b)]);
        ([vec![], vec![]], spawn.collect::<Vec<_>>())
    } else {
        ([side(&p0), side(&p1)], vec![])
    };
    let vision = if fog { "units" } else { "full" };
    let text = format!(
        r#"{{"name": "mirror", "width": {WIDTH}, "height": {HEIGHT},
            "players": [{{"units": [{}], "vision": "{vision}"}},
                        {{"units": [{}], "vision": "{vision}"}}],
            "triggers": [{{"name": "place", "when": {{"frame": {{"frame": 0}}}},
                           "spawn": [{}]}}],
            "opponent": "builtin", "scoring": "win_loss",
            "end": {{"eliminated": [0, 1], "frame_limit": 20000}}}}"#,
        units[0].join(","),
        units[1].join(","),
        spawn.join(",")
    );
    Scenario::from_json(&text, "mirror").unwrap()
}

/// Plays `fights` episodes (run seed 1) builtin against builtin and asserts that player
/// 0 won a share of the decided ones within three standard deviations of a fair coin's.
fn assert_fair(n: usize, fog: bool, alternate: bool, fights: u32) {
    let s = mirrored(n, fog, alternate);
    let (mut wins, mut decided) = (0u32, 0u32);
    for i in 0..fights {
        let (mut a, mut b) = (Builtin::new(), Builtin::new());
        if let Some(p) = run_nth_episode(&s, [&mut a, &mut b], 1, i).winner {
            decided += 1;
            wins += u32::from(p == 0);
        }
    }
    let half = decided as f64 / 2.0;
    let margin = 3.0 * (decided as f64 * 0.25).sqrt();
    assert!(
        decided * 10 >= fights * 9,
        "{n} v {n}: only {decided} of {fights} fights decided"
    );
    assert!(
        (wins as f64 - half).abs() <= margin,
        "{n} v {n} Dragoons, {}: player 0 won {wins} of {decided} decided mirrored fights \
         (fair: {:.0}..={:.0})",
        if fog {
            "fog for both"
        } else {
            "full vision for both"
        },
        half - margin,
        half + margin
    );
}

#[test]
fn a_mirrored_six_against_six_favours_neither_side() {
    for (fog, alternate) in [(false, false), (true, false), (false, true), (true, true)] {
        assert_fair(6, fog, alternate, 1000);
    }
}

#[test]
fn a_mirrored_fifty_against_fifty_favours_neither_side() {
    assert_fair(50, false, false, 400);
    assert_fair(50, true, false, 400);
}
