//! The replay path end to end, without StarCraft: replays derived from the real Benzene
//! frame-0 buffer (the enemy's Marines added where a replay shows them, the SCVs ordered to
//! move, attack and fall back, units moved and destroyed frame by frame, as BWAPI would
//! write them) go through the relay's replay recorder into learning traces; `qsrmicro
//! train` learns a model from them, and `qsrmicro bench` plays that model on the map
//! `--save-map` wrote from the replay's first frame.

use clap::Parser;
use qsrmicro::cli::{Cli, Cmd};
use qsrmicro::game::{Command, UnitType};
use qsrmicro::run::report::BenchReport;
use qsrmicro::trace::{TraceSource, read_trace};
use qsrmicro_bridge::convert::{map_info, orders};
use qsrmicro_bridge::game_data::GameDataBuffer;
use qsrmicro_bridge::map_file::{read_map, write_map};
use qsrmicro_bridge::replay::{ReplayError, ReplayRecorder, trace_path};
use qsrmicro_bridge::source::{GameSource, RawUnit};
use std::path::{Path, PathBuf};

const SCV: i32 = 7;
const MARINE: i32 = 0;
/// Frames of each derived replay.
const FRAMES: i32 = 160;
/// The replays' random seeds (one episode each).
const SEEDS: [u32; 4] = [11, 22, 33, 44];

fn benzene() -> GameDataBuffer {
    GameDataBuffer::load_zlib(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/benzene_frame0_buffer.bin"),
    )
    .unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("qsrmicro-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
}

/// Moves `u` up to `speed` px toward `to`, setting its velocity and facing.
fn step_toward(u: &mut RawUnit, to: (i32, i32), speed: f64) {
    let (dx, dy) = (f64::from(to.0 - u.x), f64::from(to.1 - u.y));
    let d = (dx * dx + dy * dy).sqrt();
    if d < 1.0 {
        (u.vx, u.vy) = (0.0, 0.0);
        return;
    }
    let k = speed.min(d) / d;
    (u.vx, u.vy) = (dx * k, dy * k);
    u.x += u.vx.round() as i32;
    u.y += u.vy.round() as i32;
    u.angle = dy.atan2(dx).rem_euclid(std::f64::consts::TAU);
}

/// One derived replay: the Benzene game, seen as a replay, frame by frame.
struct Script {
    b: GameDataBuffer,
    me: i32,
    enemy: i32,
    home: (i32, i32),
    scvs: Vec<RawUnit>,
    /// The Marines near the base.
    marines: Vec<RawUnit>,
    /// A Marine at the enemy's start location, never in the SCVs' sight.
    far: RawUnit,
    /// Phase offset of the SCVs' orders, frames (differs between replays).
    offset: i32,
}

impl Script {
    fn new(seed: u32) -> Script {
        let mut b = benzene();
        let me = b.self_player().unwrap();
        let enemy = b
            .players()
            .iter()
            .find(|p| p.participating && !p.neutral && p.id != me)
            .unwrap()
            .id;
        b.set_replay(true);
        b.set_random_seed(seed);
        let scvs: Vec<RawUnit> = b
            .units()
            .into_iter()
            .filter(|u| u.player == me && u.bwapi_type == SCV)
            .collect();
        assert_eq!(scvs.len(), 4);
        let n = scvs.len() as i32;
        let home = (
            scvs.iter().map(|u| u.x).sum::<i32>() / n,
            scvs.iter().map(|u| u.y).sum::<i32>() / n,
        );
        // Three Marines come from the map centre's side, inside the SCVs' sight (224 px);
        // a fourth stays at the enemy's start location, out of sight.
        let walk = map_info(&b).walk;
        let (w, h) = b.map_size_px();
        let to_centre = (
            w as f64 / 2.0 - home.0 as f64,
            h as f64 / 2.0 - home.1 as f64,
        );
        let len = dist(to_centre, (0.0, 0.0));
        let (dx, dy) = (to_centre.0 / len, to_centre.1 / len);
        let mut marines = Vec::new();
        for k in 0..3 {
            let side = f64::from(k - 1) * 28.0;
            let spot = (150..220)
                .step_by(5)
                .map(|r| {
                    (
                        home.0 + (dx * r as f64 - dy * side) as i32,
                        home.1 + (dy * r as f64 + dx * side) as i32,
                    )
                })
                .find(|&(x, y)| walk.walkable_px(x, y))
                .expect("open ground toward the map centre");
            marines.push(marine(9000 + k as u32, enemy, spot));
        }
        let far = b
            .start_locations()
            .into_iter()
            .map(|(x, y)| (x * 32 + 64, y * 32 + 48))
            .max_by_key(|&(x, y)| (x - home.0).pow(2) + (y - home.1).pow(2))
            .unwrap();
        let mut s = Script {
            b,
            me,
            enemy,
            home,
            scvs,
            marines,
            far: marine(9003, enemy, far),
            offset: (seed % 4) as i32 * 3,
        };
        s.write(0);
        s
    }

    fn write(&mut self, frame: i32) {
        self.b.set_frame(frame);
        for u in self.scvs.iter().chain(&self.marines).chain([&self.far]) {
            self.b.set_unit(u).unwrap();
        }
    }

    /// Advances to `frame`: new orders, moves, hits. Returns the owners of the units
    /// destroyed on this frame.
    fn step(&mut self, frame: i32) -> Vec<i32> {
        let t = frame - self.offset;
        let alive: Vec<(u32, (i32, i32))> =
            self.marines.iter().map(|m| (m.id, (m.x, m.y))).collect();
        for (i, u) in self.scvs.iter_mut().enumerate() {
            u.ground_cooldown = (u.ground_cooldown - 1).max(0);
            u.attack_frame = false;
            if t < 20 {
                u.order = orders::PLAYER_GUARD;
                continue;
            }
            let retreat = t >= 50 && (t - 50) % 45 >= 30;
            if t < 50 || retreat || alive.is_empty() {
                // Out toward the Marines, or back home to kite (15 of every 45 frames).
                let goal = if t < 50 {
                    let k = alive.get(i % alive.len().max(1)).map_or(self.home, |a| a.1);
                    (
                        (self.home.0 + k.0) / 2,
                        (self.home.1 + k.1) / 2 + 12 * i as i32 - 18,
                    )
                } else {
                    (self.home.0, self.home.1 + 12 * i as i32 - 18)
                };
                u.order = orders::MOVE;
                u.order_target = None;
                u.target = None;
                u.order_target_position = Some(goal);
                step_toward(u, goal, 4.9);
            } else {
                // Focus fire: every SCV on the first Marine still alive.
                let (id, at) = alive[0];
                u.order = orders::ATTACK_UNIT;
                u.order_target = Some(id);
                u.target = Some(id);
                u.order_target_position = None;
                if dist((u.x as f64, u.y as f64), (at.0 as f64, at.1 as f64)) > 18.0 {
                    step_toward(u, at, 4.9);
                } else {
                    (u.vx, u.vy) = (0.0, 0.0);
                    if u.ground_cooldown == 0 {
                        u.attack_frame = true;
                        u.ground_cooldown = 15;
                    }
                }
            }
        }
        // Hits land on the frame the attack starts: 5 damage (Fusion Cutter).
        let mut destroyed = Vec::new();
        for u in &self.scvs {
            if u.attack_frame
                && let Some(m) = self.marines.iter_mut().find(|m| Some(m.id) == u.target)
            {
                m.hp -= 5;
            }
        }
        // The Marines attack-move on the SCVs and fire every 15 frames (6 damage).
        for m in &mut self.marines {
            m.order = orders::ATTACK_MOVE;
            m.order_target_position = Some(self.home);
            m.ground_cooldown = (m.ground_cooldown - 1).max(0);
            let near = self
                .scvs
                .iter_mut()
                .min_by_key(|u| (u.x - m.x).pow(2) + (u.y - m.y).pow(2));
            match near {
                Some(u) if dist((u.x as f64, u.y as f64), (m.x as f64, m.y as f64)) < 128.0 => {
                    (m.vx, m.vy) = (0.0, 0.0);
                    if m.ground_cooldown == 0 {
                        m.ground_cooldown = 15;
                        u.hp -= 6;
                    }
                }
                _ => step_toward(m, self.home, 1.5),
            }
        }
        for (list, owner) in [(&mut self.scvs, self.me), (&mut self.marines, self.enemy)] {
            for u in list.iter().filter(|u| u.hp <= 0) {
                self.b.remove_unit(u.id);
                destroyed.push(owner);
            }
            list.retain(|u| u.hp > 0);
        }
        self.write(frame);
        destroyed
    }
}

fn marine(id: u32, player: i32, (x, y): (i32, i32)) -> RawUnit {
    RawUnit {
        id,
        bwapi_type: MARINE,
        player,
        x,
        y,
        vx: 0.0,
        vy: 0.0,
        angle: 0.0,
        // Wounded (an earlier fight of the replay).
        hp: 25,
        shields: 0,
        ground_cooldown: 0,
        attack_frame: false,
        order: orders::PLAYER_GUARD,
        order_target: None,
        order_target_position: None,
        target: None,
        target_position: None,
        completed: true,
    }
}

/// Plays one derived replay through the recorder; the units each side lost.
fn record(dir: &Path, seed: u32, only: Option<i32>) -> (Script, [u32; 2]) {
    let mut s = Script::new(seed);
    let mut rec = ReplayRecorder::new(dir, only);
    rec.begin(&s.b).unwrap();
    rec.frame(&s.b).unwrap();
    let mut lost = [0, 0];
    for f in 1..FRAMES {
        for owner in s.step(f) {
            rec.unit_destroyed(owner, false);
            lost[usize::from(owner != s.me)] += 1;
        }
        rec.frame(&s.b).unwrap();
    }
    let eps = rec.finish(false).unwrap();
    assert_eq!(eps.len(), if only.is_some() { 1 } else { 2 });
    (s, lost)
}

fn run_cli(args: &[&str]) -> String {
    let cli = Cli::try_parse_from(std::iter::once("qsrmicro").chain(args.iter().copied()))
        .unwrap_or_else(|e| panic!("{args:?}: {e}"));
    match cli.command {
        Cmd::Train(a) => a.run(),
        Cmd::Bench(a) => a.run(),
        _ => unreachable!("train and bench only"),
    }
    .unwrap_or_else(|e| panic!("{args:?}: {e:#}"))
}

#[test]
fn replays_become_a_trace_that_trains_a_model_that_plays_the_saved_map() {
    let dir = temp_dir("replay-trace");
    let mut me = 0;
    let mut lost_all = [0, 0];
    for &seed in &SEEDS {
        let (s, lost) = record(&dir, seed, None);
        me = s.me;
        lost_all = [lost_all[0] + lost[0], lost_all[1] + lost[1]];
    }
    assert!(
        lost_all[1] > 0,
        "the SCVs kill Marines in the derived replays"
    );
    let b = Script::new(SEEDS[0]).b;
    let players = b.players();
    let name = &players.iter().find(|p| p.id == me).unwrap().name;
    let map = map_info(&b);
    let map_name = qsrmicro_bridge::convert::display_map_name(&b);
    let path = trace_path(&dir, name, &map_name);
    assert!(path.exists(), "{}", path.display());

    // The same replay again (a folder gone round) is not recorded twice.
    let mut again = ReplayRecorder::new(&dir, None);
    let begun = again.begin(&b).unwrap();
    assert!(
        begun.recording.is_empty() && begun.already.len() == 2,
        "{begun:?}"
    );
    assert!(!again.recording());

    // The trace: the project's format, one episode per replay, appended.
    let t = read_trace(&path).unwrap();
    assert!(t.dropped.is_none());
    let h = &t.header;
    assert_eq!(h.format, "qsrmicro-trace");
    assert_eq!(h.source, TraceSource::Replay);
    assert_eq!(h.agent, format!("replay:{name}"));
    assert_eq!((h.player, h.seed), (0, 0));
    assert_eq!(h.map, map_name);
    assert_eq!(h.map_info.walk, map.walk, "the real walkability");
    assert_eq!(t.episodes.len(), SEEDS.len());
    let mut kills = 0;
    for (i, ep) in t.episodes.iter().enumerate() {
        assert_eq!(ep.episode, i as u32);
        assert_eq!(ep.seed, u64::from(SEEDS[i]), "the replay's random seed");
        assert_eq!(ep.frames.len(), FRAMES as usize);
        assert_eq!(ep.end.frames, FRAMES as u32);
        assert!(!ep.end.disconnected);
        kills += ep.end.score[0].kills;
        assert_eq!(ep.end.score_value, f64::from(ep.end.score[0].kills));
        let f0 = &ep.frames[0];
        assert_eq!(
            f0.obs.own.len(),
            4,
            "four SCVs; the Command Center left out"
        );
        assert!(
            f0.obs
                .own
                .iter()
                .all(|u| u.player == 0 && u.unit_type == UnitType::TerranScv)
        );
        // Fog: the three Marines near the base are seen, the one at the far start is not.
        let seen: Vec<u32> = f0.obs.enemies.iter().map(|u| u.id).collect();
        assert_eq!(seen, vec![9000, 9001, 9002], "episode {i}");
        assert!(f0.obs.enemies.iter().all(|u| u.player == 1));
        // Actions: the SCVs' orders as commands, once per change.
        let all: Vec<&Command> = ep.frames.iter().flat_map(|f| &f.commands).collect();
        let moves = all
            .iter()
            .filter(|c| matches!(c, Command::Move { .. }))
            .count();
        let attacks = all
            .iter()
            .filter(
                |c| matches!(c, Command::Attack { target, .. } if (9000..9003).contains(target)),
            )
            .count();
        assert!(
            moves >= 4 && attacks >= 4,
            "{moves} moves, {attacks} attacks"
        );
        let quiet = ep.frames.iter().filter(|f| f.commands.is_empty()).count();
        assert!(
            quiet > FRAMES as usize / 2,
            "commands only when orders change ({quiet} quiet frames)"
        );
        // The running score is in the observations.
        assert_eq!(ep.frames.last().unwrap().obs.score, ep.end.score[0]);
    }
    assert_eq!(kills, lost_all[1]);
    // The other player's trace: the Marines are its own units.
    let other = players
        .iter()
        .find(|p| p.participating && !p.neutral && p.id != me)
        .unwrap();
    let t2 = read_trace(&trace_path(&dir, &other.name, &map_name)).unwrap();
    assert_eq!(t2.episodes.len(), SEEDS.len());
    assert!(
        t2.episodes[0].frames[0]
            .obs
            .own
            .iter()
            .all(|u| u.unit_type == UnitType::TerranMarine && u.player == 0)
    );

    // `qsrmicro train` reads it unchanged.
    let model = dir.join("replay-model.json.gz");
    let out = run_cli(&[
        "train",
        "--traces",
        path.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
        "--search-iterations",
        "2",
        "--folds",
        "2",
    ]);
    assert!(out.contains(&format!("on {} ", SEEDS.len())), "{out}");
    eprintln!(
        "trace {} bytes; train: {out}",
        std::fs::metadata(&path).unwrap().len()
    );
    assert!(model.exists());

    // The map of the replay's first frame, and the learned bot playing it.
    let saved = dir.join("benzene.json");
    let first = Script::new(SEEDS[0]);
    write_map(&first.b, me, 600, &saved).unwrap();
    let s = read_map(&saved).unwrap();
    assert_eq!(s.file().players[0].units.len(), 4);
    assert_eq!(s.file().players[1].units.len(), 4, "the Marines");
    let report = run_cli(&[
        "bench",
        "--map",
        saved.to_str().unwrap(),
        "--agents",
        &format!("learned:{}", model.display()),
        "--episodes",
        "3",
        "--json",
    ]);
    let r: BenchReport = serde_json::from_str(&report).unwrap();
    eprintln!("bench: {report}");
    assert_eq!(r.results.len(), 1);
    assert_eq!(r.results[0].episodes, 3);
    // The learned SCVs play: they walk and attack (the agent's own counts).
    let c = &r.results[0].counters;
    assert!(c["moves"] > 0 && c["attacks"] > 0, "{c:?}");
    assert!(r.results[0].frames_mean > 0.0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_units_in_a_replay_are_errors_naming_frame_unit_and_field() {
    let dir = temp_dir("replay-bad");
    let mut s = Script::new(5);
    let mut rec = ReplayRecorder::new(&dir, None);
    rec.begin(&s.b).unwrap();
    rec.frame(&s.b).unwrap();
    s.step(1);
    let mut u = s.scvs[0].clone();
    u.bwapi_type = 9999;
    s.b.set_unit(&u).unwrap();
    let e = rec.frame(&s.b).unwrap_err();
    assert!(matches!(e, ReplayError::BadUnit { .. }));
    assert_eq!(
        e.to_string(),
        format!(
            "frame 1: unit {}: type id 9999 is not a BWAPI 4.4 unit type",
            u.id
        )
    );
    u.bwapi_type = SCV;
    u.player = 40;
    s.b.set_unit(&u).unwrap();
    let e = rec.frame(&s.b).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "frame 1: unit {}: player 40 is not a BWAPI player slot (0..12)",
            u.id
        )
    );
    // An abandoned replay writes no episode.
    rec.abandon();
    let t = read_trace(&trace_path(
        &dir,
        &s.b.players()[s.me as usize].name,
        &qsrmicro_bridge::convert::display_map_name(&s.b),
    ))
    .unwrap();
    assert!(t.episodes.is_empty());
    // A player that does not play, and a game with one side, are refused.
    let e = ReplayRecorder::new(&dir, Some(7)).begin(&s.b).unwrap_err();
    assert!(
        e.to_string()
            .contains("--trace-player 7 is not a playing player"),
        "{e}"
    );
    assert!(rec.frame(&s.b).is_err(), "no frames before begin");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_replay_cut_short_keeps_its_frames_marked_disconnected() {
    let dir = temp_dir("replay-cut");
    let mut s = Script::new(9);
    let mut rec = ReplayRecorder::new(&dir, Some(s.me));
    rec.begin(&s.b).unwrap();
    for f in 0..30 {
        if f > 0 {
            s.step(f);
        }
        rec.frame(&s.b).unwrap();
    }
    let eps = rec.finish(true).unwrap();
    assert_eq!(eps.len(), 1);
    let t = read_trace(&eps[0].path).unwrap();
    assert_eq!(t.episodes.len(), 1);
    assert_eq!(t.episodes[0].frames.len(), 30);
    assert!(t.episodes[0].end.disconnected);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_same_replay_gives_the_same_trace_bit_for_bit() {
    let (a, b) = (temp_dir("replay-same-a"), temp_dir("replay-same-b"));
    let (s, _) = record(&a, 11, None);
    record(&b, 11, None);
    let name = &s.b.players()[s.me as usize].name;
    let map = qsrmicro_bridge::convert::display_map_name(&s.b);
    let bytes = |d: &Path| std::fs::read(trace_path(d, name, &map)).unwrap();
    assert_eq!(bytes(&a), bytes(&b));
    std::fs::remove_dir_all(&a).ok();
    std::fs::remove_dir_all(&b).ok();
}

#[test]
fn players_of_the_same_name_get_a_trace_each() {
    let dir = temp_dir("replay-twins");
    let mut s = Script::new(3);
    for p in [s.me, s.enemy] {
        s.b.set_player_name(p as usize, "Computer").unwrap();
    }
    let begun = ReplayRecorder::new(&dir, None).begin(&s.b).unwrap();
    let mut names: Vec<String> = begun
        .recording
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let map =
        qsrmicro_bridge::replay::clean_name(&qsrmicro_bridge::convert::display_map_name(&s.b));
    let mut want = vec![
        format!("Computer_{}_{map}.trace.gz", s.me),
        format!("Computer_{}_{map}.trace.gz", s.enemy),
    ];
    want.sort();
    assert_eq!(names, want);
    std::fs::remove_dir_all(&dir).ok();
}

/// One derived replay in which players leave the game (`leftGame`, BWAPI's `PlayerLeft`
/// event) on the frames given; the episode end of each side's trace.
fn record_leaving(
    dir: &Path,
    seed: u32,
    leaving: &[(bool, i32)],
) -> (Script, Vec<(i32, qsrmicro::trace::EpisodeEnd)>) {
    let mut s = Script::new(seed);
    let mut rec = ReplayRecorder::new(dir, None);
    rec.begin(&s.b).unwrap();
    rec.frame(&s.b).unwrap();
    for f in 1..FRAMES {
        for owner in s.step(f) {
            rec.unit_destroyed(owner, false);
        }
        for &(mine, at) in leaving {
            if at == f {
                let who = if mine { s.me } else { s.enemy };
                s.b.set_player_left(who as usize, true).unwrap();
            }
        }
        rec.frame(&s.b).unwrap();
    }
    let eps = rec.finish(false).unwrap();
    let ends = eps
        .iter()
        .map(|e| {
            let t = read_trace(&e.path).unwrap();
            assert_eq!(t.episodes.len(), 1);
            assert_eq!(e.winner, t.episodes[0].end.winner);
            (e.player, t.episodes[0].end.clone())
        })
        .collect();
    (s, ends)
}

#[test]
fn the_player_still_in_the_game_when_the_replay_ends_is_its_winner() {
    // The enemy leaves on frame 100: each trace names the player who stayed.
    let dir = temp_dir("replay-winner");
    let (s, ends) = record_leaving(&dir, 5, &[(false, 100)]);
    assert_eq!(ends.len(), 2);
    for (player, end) in &ends {
        // Player 0 of a trace is its recorded player; the other side is player 1.
        let want = if *player == s.me { 0 } else { 1 };
        assert_eq!(end.winner, Some(want), "BWAPI player {player}: {end:?}");
    }
    std::fs::remove_dir_all(&dir).ok();

    // Both leave: the later leaver won.
    let dir = temp_dir("replay-winner-both");
    let (s, ends) = record_leaving(&dir, 6, &[(true, 80), (false, 120)]);
    for (player, end) in &ends {
        let want = if *player == s.enemy { 0 } else { 1 };
        assert_eq!(end.winner, Some(want), "BWAPI player {player}: {end:?}");
    }
    std::fs::remove_dir_all(&dir).ok();

    // No one leaves, or both on the same frame: no winner is known.
    for (name, leaving) in [
        ("replay-winner-none", vec![]),
        ("replay-winner-tie", vec![(true, 90), (false, 90)]),
    ] {
        let dir = temp_dir(name);
        let (_, ends) = record_leaving(&dir, 7, &leaving);
        assert!(
            ends.iter().all(|(_, e)| e.winner.is_none()),
            "{name}: {ends:?}"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
