//! The emulator's reproducibility promise, pinned: the same scenario, agents and seed give
//! the same world every frame, bit for bit, on every machine and across refactorings.
//!
//! Each case plays full episodes and folds, every frame, the world's complete internal
//! state (`World::fingerprint`), both players' observations and their commands into one
//! hash. A speed-up must leave every hash unchanged. A *deliberate* change of behaviour
//! (unit data, movement, combat rules) changes them: then update the pinned values below
//! with the ones the failure message prints (`cargo test --test sim_fingerprint`), and
//! say so in the commit message.

use qsrmicro::agents::{Agent, EpisodeInfo, by_name};
use qsrmicro::game::{Command, Observation, UnitState};
use qsrmicro::run::run_episode;
use qsrmicro::sim::{Episode, EpisodeResult, Scenario, splitmix64};
use std::path::Path;

/// Agents of player 0 in every case (player 1 plays the scenario's opponent).
const AGENTS: [&str; 3] = ["builtin", "expert", "random"];
/// Episode seeds of every case.
const SEEDS: [u64; 2] = [1, 0x5E_ED0F_2026];

/// FNV-1a, 64 bit (the same on every platform).
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn i64(&mut self, v: i64) {
        self.u64(v as u64);
    }
    fn unit(&mut self, u: &UnitState) {
        self.u64(u.id as u64);
        self.u64(u.unit_type as u64);
        self.u64(u.player as u64);
        self.i64(u.x as i64);
        self.i64(u.y as i64);
        self.u64(u.vx.to_bits());
        self.u64(u.vy.to_bits());
        self.u64(u.angle.to_bits());
        self.i64(u.hp as i64);
        self.i64(u.shields as i64);
        self.i64(u.cooldown as i64);
        self.u64(u.attacking as u64);
        self.u64(u.order as u64);
        self.u64(u.order_target.map_or(u64::MAX, |t| t as u64));
        match u.order_position {
            Some(p) => {
                self.i64(p.x as i64);
                self.i64(p.y as i64);
            }
            None => self.u64(u64::MAX),
        }
        self.u64(u.visible as u64);
    }
    fn observation(&mut self, o: &Observation) {
        self.u64(o.frame as u64);
        self.u64(o.player as u64);
        self.u64(o.score.kills as u64);
        self.u64(o.score.losses as u64);
        self.u64(o.own.len() as u64);
        o.own.iter().for_each(|u| self.unit(u));
        self.u64(o.enemies.len() as u64);
        o.enemies.iter().for_each(|u| self.unit(u));
    }
    fn command(&mut self, c: &Command) {
        match *c {
            Command::Move { unit, x, y } => [0, unit as i64, x as i64, y as i64],
            Command::AttackMove { unit, x, y } => [1, unit as i64, x as i64, y as i64],
            Command::Attack { unit, target } => [2, unit as i64, target as i64, 0],
            Command::Stop { unit } => [3, unit as i64, 0, 0],
            Command::Hold { unit } => [4, unit as i64, 0, 0],
            Command::Patrol { unit, x, y } => [5, unit as i64, x as i64, y as i64],
        }
        .into_iter()
        .for_each(|v| self.i64(v));
    }
}

/// The agent of `spec`; a `learned:` model path is relative to the checkout.
fn agent(spec: &str) -> Box<dyn Agent> {
    let made = match spec.strip_prefix("learned:") {
        Some(model) => by_name(&format!(
            "learned:{}",
            Path::new(env!("CARGO_MANIFEST_DIR")).join(model).display()
        )),
        None => by_name(spec),
    };
    made.unwrap_or_else(|e| panic!("{spec}: {e}"))
}

/// Plays one episode as `run_episode` does, hashing world, observations and commands every
/// frame; the hash and the result.
fn play_hashed(s: &Scenario, agent: &str, seed: u64) -> (u64, EpisodeResult) {
    let mut agents = [self::agent(agent), self::agent(s.opponent())];
    let mut ep = Episode::new(s, seed);
    for (p, a) in agents.iter_mut().enumerate() {
        a.start_episode(&EpisodeInfo {
            map: s.map(),
            player: p as u8,
            seed: splitmix64(seed ^ (0xA6E7 + p as u64)),
            index: 0,
        });
    }
    let mut h = Fnv::new();
    let mut obs = [Observation::default(), Observation::default()];
    let mut cmds: [Vec<Command>; 2] = [Vec::new(), Vec::new()];
    loop {
        h.u64(ep.world().fingerprint());
        if let Some(r) = ep.result() {
            h.u64(r.frames as u64);
            for sc in r.score {
                h.u64(sc.kills as u64);
                h.u64(sc.losses as u64);
            }
            h.u64(r.winner.map_or(u64::MAX, |w| w as u64));
            return (h.0, r);
        }
        for p in 0..2 {
            ep.observe_into(p as u8, &mut obs[p]);
            cmds[p].clear();
            agents[p].act(&obs[p], &mut cmds[p]);
            h.observation(&obs[p]);
            cmds[p].iter().for_each(|c| h.command(c));
        }
        ep.step([&cmds[0], &cmds[1]]);
    }
}

/// The 50 vs 50 Dragoons fight of `benches/sim.rs` (benches/fifty_v_fifty.json: two blocks
/// of 5 × 10, 40 px apart).
fn fifty_v_fifty() -> Scenario {
    Scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/fifty_v_fifty.json"))
        .expect("benches/fifty_v_fifty.json")
}

/// Checks every (agent, seed) case of `s` against `pinned` (agent, seed, hash); the
/// failure lists all actual hashes ready to paste.
fn check(name: &str, s: &Scenario, agents: &[&str], pinned: &[(&str, u64, u64)]) {
    let mut actual = Vec::new();
    for &a in agents {
        for seed in SEEDS {
            let (h, r) = play_hashed(s, a, seed);
            // The hashed loop is the real episode loop: same result as `run_episode`.
            let mut agents = [agent(a), agent(s.opponent())];
            let [a0, a1] = &mut agents;
            assert_eq!(
                run_episode(s, [a0.as_mut(), a1.as_mut()], seed),
                r,
                "{name} {a} seed {seed}: hashed loop differs from run_episode"
            );
            actual.push((a, seed, h));
        }
    }
    let table: String = actual
        .iter()
        .map(|(a, s, h)| format!("        (\"{a}\", {s:#x}, {h:#018x}),\n"))
        .collect();
    let expected: Vec<(&str, u64, u64)> = pinned.to_vec();
    assert!(
        actual == expected,
        "{name}: the emulator's frame-by-frame state changed for the same seeds \
         (reproducibility broken). If this is a deliberate behaviour change, update the \
         pinned hashes of {name} in tests/sim_fingerprint.rs to:\n{table}"
    );
}

fn map(file: &str) -> Scenario {
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("maps")
            .join(file),
    )
    .expect("map")
}

#[test]
fn dragoons_vs_hydralisks_is_reproducible() {
    check(
        "dragoons_vs_hydralisks",
        &map("dragoons_vs_hydralisks.json"),
        &AGENTS,
        &[
            ("builtin", 0x1, 0xce02a37d6422f802),
            ("builtin", 0x5eed0f2026, 0xce1ee75eae0b054e),
            ("expert", 0x1, 0x2929ba370488836e),
            ("expert", 0x5eed0f2026, 0xffcdec87660d887a),
            ("random", 0x1, 0x035b9d21b4e14658),
            ("random", 0x5eed0f2026, 0x49db951ed98e181c),
        ],
    );
}

#[test]
fn dragoons_vs_hydralisks_rotated_is_reproducible() {
    check(
        "dragoons_vs_hydralisks_rotated",
        &map("dragoons_vs_hydralisks_rotated.json"),
        &AGENTS,
        &[
            ("builtin", 0x1, 0xb37a121c97b81046),
            ("builtin", 0x5eed0f2026, 0xb660f88fa17f8fe7),
            ("expert", 0x1, 0xbbd654754be22feb),
            ("expert", 0x5eed0f2026, 0x0f7f0b747a615c76),
            ("random", 0x1, 0x9b64f9105e005e54),
            ("random", 0x5eed0f2026, 0xb4d3fb95c5326cb8),
        ],
    );
}

#[test]
fn kiting_is_reproducible() {
    check(
        "kiting",
        &map("kiting.json"),
        &AGENTS,
        &[
            ("builtin", 0x1, 0xd9d902deb353a443),
            ("builtin", 0x5eed0f2026, 0x19f3c151c88b6878),
            ("expert", 0x1, 0x8d68072ac14f8748),
            ("expert", 0x5eed0f2026, 0x696301875fed48d9),
            ("random", 0x1, 0x0764e94a2e96bf26),
            ("random", 0x5eed0f2026, 0xbaefcbafa3926eac),
        ],
    );
}

#[test]
fn kiting_resized_is_reproducible() {
    check(
        "kiting_resized",
        &map("kiting_resized.json"),
        &AGENTS,
        &[
            ("builtin", 0x1, 0xe2f92d6759e75c3f),
            ("builtin", 0x5eed0f2026, 0x836d380bec343202),
            ("expert", 0x1, 0x7eb70af0ccabdfe5),
            ("expert", 0x5eed0f2026, 0xa658653bd8a505d0),
            ("random", 0x1, 0xaa45771f918e119e),
            ("random", 0x5eed0f2026, 0x5d5627d7c28e55e7),
        ],
    );
}

#[test]
fn fall_of_the_empire_is_reproducible() {
    check(
        "fall_of_the_empire",
        &map("fall_of_the_empire.json"),
        &AGENTS,
        &[
            ("builtin", 0x1, 0x3511416ddab00bae),
            ("builtin", 0x5eed0f2026, 0xd286924dd247aa73),
            ("expert", 0x1, 0x3eae07f5fbce9783),
            ("expert", 0x5eed0f2026, 0xd164ae401aee1843),
            ("random", 0x1, 0x85a14402af819809),
            ("random", 0x5eed0f2026, 0xbd97208d4e423c5f),
        ],
    );
}

#[test]
fn fall_of_the_empire_mirrored_is_reproducible() {
    check(
        "fall_of_the_empire_mirrored",
        &map("fall_of_the_empire_mirrored.json"),
        &AGENTS,
        &[
            ("builtin", 0x1, 0x95c47c3aac60e5d8),
            ("builtin", 0x5eed0f2026, 0x79932ff80ac5f216),
            ("expert", 0x1, 0x3a45f3b659312577),
            ("expert", 0x5eed0f2026, 0x1a981079bc3989fc),
            ("random", 0x1, 0x276c5910d420e627),
            ("random", 0x5eed0f2026, 0x773f25f9fcb52a9c),
        ],
    );
}

#[test]
fn fifty_v_fifty_dragoons_is_reproducible() {
    check(
        "50v50",
        &fifty_v_fifty(),
        &["builtin"],
        &[
            ("builtin", 0x1, 0x23425e284d47dcda),
            ("builtin", 0x5eed0f2026, 0xcf2843930085b989),
        ],
    );
}

/// Shipped models playing, (map, agent, hash of each of `SEEDS`): one model in the map's
/// frame on the kiting arena, one in the nearest enemy's frame on the 2v3 arena. A change
/// of features, encoding, model loading or realisation that changes how a model plays
/// changes these (the models' play floors are in tests/model_play_floors.rs). A renamed
/// model is a one-line edit.
const LEARNED: [(&str, &str, [u64; 2]); 2] = [
    (
        "kiting.json",
        "learned:models/kiting-qsr-dagger.json.gz",
        [0xb7123c25ba038696, 0xc3e55601edb39595],
    ),
    (
        "dragoons_vs_hydralisks.json",
        "learned:models/dragoons_vs_hydralisks.json.gz",
        [0x5ca20bf2dd194048, 0xe7fc3c86a5274ba2],
    ),
];

#[test]
fn learned_models_are_reproducible() {
    for (file, spec, hashes) in LEARNED {
        let pinned: Vec<_> = SEEDS
            .iter()
            .zip(hashes)
            .map(|(&s, h)| (spec, s, h))
            .collect();
        check(&format!("learned on {file}"), &map(file), &[spec], &pinned);
    }
}

#[test]
fn fingerprint_sees_a_one_pixel_difference() {
    // Two worlds that differ only in one unit's spawn pixel must not share a fingerprint.
    // Positions are kept in 1/256 px, but units spawn on whole pixels (256 subpixels
    // apart) and nothing public places one between them.
    use qsrmicro::game::UnitType;
    use qsrmicro::sim::World;
    let mut a = World::open(640, 480, 1);
    let mut b = World::open(640, 480, 1);
    a.spawn(0, UnitType::ProtossDragoon, 100, 100);
    b.spawn(0, UnitType::ProtossDragoon, 100, 101);
    assert_ne!(a.fingerprint(), b.fingerprint());
    let mut c = World::open(640, 480, 2);
    c.spawn(0, UnitType::ProtossDragoon, 100, 100);
    assert_ne!(
        a.fingerprint(),
        c.fingerprint(),
        "the random stream is part of it"
    );
}
