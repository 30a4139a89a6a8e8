//! The world of the emulator: units in fixed point, orders, movement, collision, combat,
//! one frame at a time. Everything is integer arithmetic on 1/256 px positions and speeds
//! and the only chance (weapon cooldown jitter, the miss roll, the start delay after a
//! player order) comes from a seeded PCG stream, so a rerun with the same seed and
//! commands is bit-identical.
//!
//! Units are updated one after the other each frame, as BW does (a unit sees the units
//! updated before it at their new positions), through the slots ascending or descending
//! as a coin seeded by the world's seed says; bullets land after every unit has been
//! updated.

use super::combat::{Bullet, hit_damage, jittered_cooldown};
use super::direction::{
    cos65536, direction_delta, direction_of, sin65536, to_radians, turn_towards,
};
use super::grid::{CELL, SpatialGrid};
use super::pathing::{PathScratch, Terrain, clearance_needed, plan};
use crate::game::{
    Command, MapInfo, Observation, Order, PlayerId, Position, Race, Rect, Score, Splash, UnitId,
    UnitState, UnitType, UnitTypeData, approx_distance, box_distance, box_gaps, splitmix64,
};
use rand::{Rng, RngExt, SeedableRng};
use rand_pcg::Pcg32;
use std::sync::Arc;

/// How far beyond its acquisition range (`UnitTypeData::acquisition_range`) a unit chases
/// a target it acquired before it gives up (and an attack-moving one resumes its walk),
/// pixels. Our choice: BW chases on while the target is seen, but re-targets (see
/// `World::keep_or_acquire`), which most chases end in first.
pub const CHASE_LEASH: i32 = 96;
/// Half the side of the square around a unit that is hit in which its allies take the
/// attacker as their target, pixels (OpenBW `on_unit_damage`, `on_hit_aoe_change_target`).
pub const HELP_RANGE: i32 = 96;
/// Facing tolerance before a weapon fires, 1/256 circle (about 22.5°): weapons.dat's
/// attack angle, which neither OpenBW's source nor BWAPI gives; 16 is an estimate.
pub const ATTACK_ANGLE: i32 = 16;
/// Units with acceleration 1 turn in place while they face this far or more (1/256
/// circle, 45°) from their direction of travel, and walk at top speed otherwise (OpenBW
/// `update_current_speed_towards_waypoint`, movement type iscript).
pub const WALK_ANGLE: i32 = 32;
/// Protoss shield regeneration, 1/256 shield point per frame.
pub const SHIELD_REGEN_256: i32 = 7;
/// Zerg hit point regeneration, 1/256 hp per frame.
pub const ZERG_REGEN_256: i32 = 4;
/// A goal that moved farther than this from where a path was planned to triggers a
/// replan, pixels.
const REPLAN_DISTANCE: i32 = 32;
/// Frames without progress after which a unit replans (pushed off its path by others).
const STUCK_FRAMES: u16 = 12;
/// Least frames between two path searches of one unit.
const REPLAN_PERIOD: u32 = 8;
/// Frames between target scans of a unit without a target (OpenBW `main_order_timer` 15
/// in `order_PlayerGuard`, `order_AttackMove`, `order_HoldPosition`, `order_Patrol`;
/// with the order cadence a scan comes every 18 frames in effect).
pub const ACQUIRE_PERIOD: u32 = 15;
/// A unit's main order runs when its order timer is 0, which then restarts at this value:
/// every 9th frame (OpenBW `execute_main_order`, `order_process_timer = 8`).
pub const ORDER_PERIOD: u8 = 8;
/// Least frames between two re-aims of a chasing unit's move target at its target
/// (OpenBW `move_target_timer` 15, `set_unit_move_target` / `try_follow_unit`).
pub const REAIM_PERIOD: u32 = 15;
/// Most frames a unit moved by its animation script waits before it sets off from rest
/// after a player order that moves it (OpenBW `movement_UM_StartPath`: a delay of
/// `lcg_rand(51, 0, 2)` frames, spent in `UM_UIOrderDelay`, for flingy movement type 2
/// when the order came from a player action, `user_action_flags & 2`).
pub const START_DELAY_MAX: u8 = 2;
/// Frames blocked on the last leg of a move after which the unit stops there.
const GIVE_UP_FRAMES: u16 = 24;
/// Blocked frames after which a unit waiting behind a moving unit stops waiting and
/// looks for a way around (OpenBW `movement_UM_WaitFree`: at a `pathing_collision_counter`
/// of 25 it force-moves free or repaths around the movers).
pub const WAIT_FREE_FRAMES: u8 = 25;
/// Blocked frames after which a unit standing on another's goal lets that one stop
/// where it is (OpenBW `movement_UM_FixCollision`: a blocker on the goal whose
/// `pathing_collision_counter` is 30 or more ends the blocked unit's move).
pub const GOAL_BLOCKER_FRAMES: u8 = 30;
/// Frames a unit that sidestepped a blocking unit keeps veering to that side.
const DETOUR_FRAMES: u8 = 10;
/// How far a detour veers from the direction of travel, 1/256 circle (56°).
const DETOUR_ANGLE: i32 = 40;
/// Worlds with more units than this work out each frame's sight once after the step
/// (see `World::update_sight`); smaller ones scan in `observe_into`.
const SIGHT_CACHE_MIN: usize = 24;

/// One unit of the emulator (internal representation, fixed point).
#[derive(Clone, Debug)]
pub(crate) struct Unit {
    pub id: UnitId,
    pub ty: UnitType,
    pub d: &'static UnitTypeData,
    pub player: PlayerId,
    pub alive: bool,
    /// Centre, 1/256 px.
    pub x: i32,
    pub y: i32,
    /// Facing, 1/256 circle (0 = east, clockwise).
    pub heading: i32,
    /// Direction of travel, 1/256 circle: BW's velocity direction, which for units with
    /// acceleration turns slower than the facing and keeps the momentum of a slide
    /// (see `turn_legs`); the same as `heading` for units that walk by animation.
    pub travel: i32,
    /// Current speed along the direction of travel, 1/256 px per frame.
    pub speed: i32,
    /// What is left of a stop slide, 1/256 px: a unit with acceleration that stops while
    /// moving slides one halt distance ahead along its direction of travel (OpenBW
    /// `stop_flingy` puts its move target there); 0 when not sliding.
    pub slide: i32,
    /// Displacement of the last frame, 1/256 px.
    pub vx: i32,
    pub vy: i32,
    /// Hit points and shields, 1/256.
    pub hp: i32,
    pub shields: i32,
    /// Frames until the weapon is ready.
    pub cooldown: i32,
    /// Frames of attack animation left before the damage is applied (0: not attacking).
    pub anim: i32,
    pub anim_target: UnitId,
    /// Whether the next attack is a repeated one (shorter animation).
    pub streak: bool,
    pub order: Order,
    /// Target of an `Attack` order.
    pub order_target: Option<UnitId>,
    /// Goal of a `Move` / `AttackMove` / `Patrol` order, pixels.
    pub order_pos: Option<(i32, i32)>,
    /// Where a `Patrol` order turns back to, pixels (the unit's position when given).
    pub patrol_from: Option<(i32, i32)>,
    /// Target the unit acquired by itself (idle or attack-moving).
    pub auto_target: Option<UnitId>,
    /// Whether `auto_target` is an attacker it answers (it hit this unit or an ally
    /// within `HELP_RANGE`): chased while in sight, without the leash.
    pub answering: bool,
    /// Waypoints (pixels) toward `path_goal`, next one at `path_i`.
    pub path: Vec<(i32, i32)>,
    pub path_i: usize,
    pub path_goal: Option<(i32, i32)>,
    pub stuck: u16,
    /// BW's `pathing_collision_counter`: one more per blocked frame (waiting included);
    /// a frame that moves brings it down to 2, then by one per frame (OpenBW
    /// `movement_UM_FollowPath`). Saturates at 255.
    pub collisions: u8,
    /// Frame of the last path search.
    pub planned_at: u32,
    /// Detour around a blocking unit: side (+1 right, −1 left of the heading) and frames left.
    pub detour: (i8, u8),
    /// Walk-tile clearance the unit's box needs (see `pathing::clearance_needed`).
    pub need: u8,
    /// Frames until the main order runs again (see `ORDER_PERIOD`).
    pub order_timer: u8,
    /// What the last run of the main order asked of the legs, kept until the next run.
    legs: Legs,
    /// First frame of the next target scan (see `ACQUIRE_PERIOD`).
    pub next_scan: u32,
    /// A chase's move target: the target, the point aimed at (pixels) and the frame of
    /// the aim (see `REAIM_PERIOD`).
    pub aim: Option<(UnitId, (i32, i32), u32)>,
    /// A player order that moves the unit came and its start delay is still to be drawn:
    /// the next time the unit sets off from rest (BW's `user_action_flags & 2`, which
    /// survives until `UM_StartPath` takes it; see `START_DELAY_MAX`).
    pub start_pending: bool,
    /// Frames the unit still waits before it sets off (0..=`START_DELAY_MAX`).
    pub start_delay: u8,
    /// Whether the legs were asked to walk last frame (BW: past `UM_StartPath`, on a
    /// path); a unit that stands, faces or attacks is at rest.
    pub walking: bool,
    /// The frame of its walk cycle a unit walking by animation steps next
    /// (`UnitTypeData::walk_cycle`); 0 at rest, as BW restarts the Walking animation
    /// each time a unit sets off.
    pub walk_phase: u8,
}

/// A step a ground unit found blocked on every side: the inputs of the collision search
/// and, per candidate step, the unit whose box blocked it (with that box's version in
/// `World::box_ver`). With the same inputs, every candidate whose blocker has not moved
/// is blocked again (terrain and map edges do not change, and more units only block
/// more), so the same step is blocked again and need not be searched: a cache that
/// changes no result.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BlockedStep {
    /// Centre, 1/256 px.
    x: i32,
    y: i32,
    /// The step tried, 1/256 px.
    dx: i32,
    dy: i32,
    travel: i32,
    speed: i32,
    /// Whether the sidesteps at right angles were tried too (`stuck >= 2`).
    wide: bool,
    /// Per candidate step (see `World::try_move_among`): the slot that blocked it and
    /// its box version; `(NO_BLOCKER, 0)` for a step blocked by terrain or the map edge
    /// or not tried.
    blockers: [(u32, u32); 7],
}

/// `BlockedStep::blockers` entry of a step no unit blocked.
const NO_BLOCKER: u32 = u32::MAX;

impl Unit {
    pub fn px(&self) -> (i32, i32) {
        (self.x >> 8, self.y >> 8)
    }
    pub fn bbox(&self) -> Rect {
        let (x, y) = self.px();
        Rect::unit_box(self.ty, x, y)
    }
    fn range(&self) -> i32 {
        self.d.weapon.map_or(0, |w| w.max_range)
    }
    /// Whether this unit's weapon can hit `other`.
    fn can_hit(&self, other: &Unit) -> bool {
        self.d.weapon_against(other.d).is_some()
    }
}

/// What a unit's order asks of its legs this frame.
#[derive(Clone, Copy, Debug)]
enum Legs {
    /// Stand (units with acceleration slide to a halt).
    Stay,
    /// Stand and turn toward a direction (1/256 circle).
    Face(i32),
    /// Walk toward a pixel point; `arrive` ends the order there (and brakes before it).
    Goto { x: i32, y: i32, arrive: bool },
}

/// What became of a unit's step this frame (see `World::step_or_resolve`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    Moved,
    /// Blocked on every side the search tried.
    Blocked,
    /// Waiting at rest behind a unit that walks on (BW's `UM_WaitFree`).
    Wait,
    /// Blocked by a unit that stays on the goal: the move ends here.
    GiveUp,
}

/// Statistics of a world, for reports and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WorldStats {
    /// Commands dropped because the unit is dead, unknown or another player's.
    pub ignored_commands: u64,
    /// A* searches run (straight lines that were clear need none).
    pub path_searches: u64,
    /// Walk tiles those searches expanded.
    pub path_tiles_expanded: u64,
}

/// The running world: units, terrain, the random stream, scores.
#[derive(Clone, Debug)]
pub struct World {
    frame: u32,
    map: Arc<MapInfo>,
    terrain: Arc<Terrain>,
    pub(crate) units: Vec<Unit>,
    rng: Pcg32,
    grid: SpatialGrid,
    scratch: PathScratch,
    score: [Score; 2],
    ignored_commands: u64,
    /// Players that see the whole map (the scenario's computer side, usually).
    full_vision: [bool; 2],
    /// Living units per player.
    alive: [u32; 2],
    /// Units each player has been given so far: a unit's order and scan phases come from
    /// its rank among its own player's units, so mirrored sides decide on the same frames.
    spawned: [u32; 2],
    /// Seeds the per-frame coin that picks the update order (see `step`).
    order_salt: u64,
    /// Scratch: boxes near the unit being moved.
    near: Vec<(Rect, u32)>,
    /// Scratch for `call_for_help`: slots near a unit that was hit.
    helpers: Vec<u32>,
    /// Bullets on their way, in the order they were fired (see `Shot`).
    shots: Vec<Shot>,
    /// Per slot, the unit's box and flags, packed for the neighbour scans (kept in step
    /// with `units`).
    slim: Vec<Slim>,
    /// Per slot, bit p: whether player p (without full vision) sees the unit, as of the
    /// end of the last step (valid while `sight_fresh`).
    seen: Vec<u8>,
    /// Per slot and player, the slot that saw the unit last (checked first next frame;
    /// `u32::MAX`: none).
    seer: Vec<[u32; 2]>,
    /// Whether `seen` reflects the current units (spawns and vision changes clear it).
    sight_fresh: bool,
    /// How far beyond its reach a ground unit's centre at the start of the frame can be
    /// from a box it may touch, pixels (see `World::gather_near`).
    near_slack: i32,
    /// Per slot, a count of the changes of the unit's box (moves and death), for
    /// `BlockedStep`.
    box_ver: Vec<u32>,
    /// Per slot, the last step the unit found blocked, to skip the same search while
    /// nothing around it has changed (see `World::try_move`); kept out of `Unit`, whose
    /// other fields the per-frame loops read, as it is large and rarely read.
    blocked: Vec<Option<BlockedStep>>,
}

/// A bullet on its way: it lands at the end of frame `lands`, after the units' update.
#[derive(Clone, Copy, Debug)]
struct Shot {
    attacker: u32,
    target: u32,
    lands: u32,
    /// The miss roll failed: it lands without damage.
    missed: bool,
}

/// What neighbour scans read of a unit, packed (20 bytes instead of a whole `Unit`).
#[derive(Clone, Copy, Debug)]
struct Slim {
    bbox: Rect,
    /// Centre, pixels.
    x: i32,
    y: i32,
    sight: i32,
    player: PlayerId,
    alive: bool,
    flyer: bool,
}

/// The largest box extent of ground unit type `d` plus the most pixels its centre moves
/// in one frame (its longest step, rounded up, plus one for the 1/256 px remainder): a box of
/// this type that touches a rectangle has its centre at the start of the frame within
/// this of it. A world keeps the largest over the ground types it has spawned.
fn near_slack(d: &UnitTypeData) -> i32 {
    let dim = d.dim_left.max(d.dim_up).max(d.dim_right).max(d.dim_down);
    dim + (d.max_step_256() >> 8) + 2
}

/// What the collision test reads of the unit being moved, gathered once per move.
struct Mover {
    /// Centre, 1/256 px.
    x: i32,
    y: i32,
    /// Box extents around the centre, pixels (as `Rect::unit_box`).
    left: i32,
    up: i32,
    right: i32,
    down: i32,
    flyer: bool,
    need: u8,
    /// Map size, pixels.
    width: i32,
    height: i32,
}

impl Mover {
    fn new(u: &Unit, map: &MapInfo) -> Mover {
        Mover {
            x: u.x,
            y: u.y,
            left: u.d.dim_left,
            up: u.d.dim_up,
            right: u.d.dim_right,
            down: u.d.dim_down,
            flyer: u.d.flyer,
            need: u.need,
            width: map.width as i32,
            height: map.height as i32,
        }
    }

    /// What blocks the unit's box moved by (dx, dy) (1/256 px): None when nothing does;
    /// `NO_BLOCKER` when it leaves the map or enters blocked terrain; else the slot of
    /// the first box in `near` it overlaps.
    fn blocker(
        &self,
        terrain: &Terrain,
        map: &MapInfo,
        dx: i32,
        dy: i32,
        near: &[(Rect, u32)],
    ) -> Option<u32> {
        let (nx, ny) = ((self.x + dx) >> 8, (self.y + dy) >> 8);
        let nb = Rect::new(
            nx - self.left,
            ny - self.up,
            nx + self.right,
            ny + self.down,
        );
        if nb.left < 0 || nb.top < 0 || nb.right >= self.width || nb.bottom >= self.height {
            return Some(NO_BLOCKER);
        }
        if self.flyer {
            return None;
        }
        let t = crate::game::WALK_TILE;
        if !terrain.passable(nx.div_euclid(t), ny.div_euclid(t), self.need)
            && !map.walk.rect_walkable(&nb)
        {
            return Some(NO_BLOCKER);
        }
        near.iter()
            .find(|(r, _)| r.intersects(&nb))
            .map(|&(_, s)| s)
    }
}

impl World {
    /// An empty world on `map` (with its prepared `terrain`), cooldown jitter seeded by `seed`.
    pub fn new(map: Arc<MapInfo>, terrain: Arc<Terrain>, seed: u64) -> World {
        World {
            frame: 0,
            grid: SpatialGrid::new(map.width, map.height),
            map,
            terrain,
            units: Vec::new(),
            rng: Pcg32::seed_from_u64(seed),
            scratch: PathScratch::default(),
            score: [Score::default(); 2],
            ignored_commands: 0,
            full_vision: [false; 2],
            alive: [0; 2],
            spawned: [0; 2],
            order_salt: splitmix64(seed ^ 0x0DE5_0A17),
            near: Vec::new(),
            helpers: Vec::new(),
            shots: Vec::new(),
            slim: Vec::new(),
            seen: Vec::new(),
            seer: Vec::new(),
            sight_fresh: false,
            near_slack: 0,
            box_ver: Vec::new(),
            blocked: Vec::new(),
        }
    }

    /// An open world of `width × height` pixels (tests, benchmarks).
    pub fn open(width: u32, height: u32, seed: u64) -> World {
        let map = Arc::new(MapInfo::open("open", width, height));
        let terrain = Arc::new(Terrain::new(&map));
        World::new(map, terrain, seed)
    }

    pub fn frame(&self) -> u32 {
        self.frame
    }
    pub fn map(&self) -> &Arc<MapInfo> {
        &self.map
    }
    pub fn score(&self, p: PlayerId) -> Score {
        self.score[p as usize & 1]
    }
    pub fn set_full_vision(&mut self, p: PlayerId, on: bool) {
        self.full_vision[p as usize & 1] = on;
        self.sight_fresh = false;
    }
    pub fn stats(&self) -> WorldStats {
        WorldStats {
            ignored_commands: self.ignored_commands,
            path_searches: self.scratch.searches,
            path_tiles_expanded: self.scratch.expanded,
        }
    }

    /// Living units of player `p`.
    pub fn alive_count(&self, p: PlayerId) -> usize {
        self.alive.get(p as usize).map_or(0, |&n| n as usize)
    }

    /// Living units of player `p` whose centre lies in `r`.
    pub fn count_in(&self, p: PlayerId, r: &Rect) -> usize {
        self.units
            .iter()
            .filter(|u| {
                u.alive && u.player == p && {
                    let (x, y) = u.px();
                    r.contains(x, y)
                }
            })
            .count()
    }

    /// The state of a unit (alive or dead) as its owner sees it; None for an unknown id.
    pub fn unit(&self, id: UnitId) -> Option<UnitState> {
        self.slot(id).map(|i| self.state_of(&self.units[i]))
    }

    fn slot(&self, id: UnitId) -> Option<usize> {
        let i = (id as usize).checked_sub(1)?;
        (i < self.units.len()).then_some(i)
    }

    fn alive_slot(&self, id: UnitId) -> Option<usize> {
        self.slot(id).filter(|&i| self.units[i].alive)
    }

    /// Whether a unit of type `t` fits at pixel (x, y): walkable terrain under its box
    /// (ground units) and no overlap with a living ground unit.
    pub fn fits(&self, t: UnitType, x: i32, y: i32) -> bool {
        let d = t.data();
        let b = Rect::unit_box(t, x, y);
        if b.left < 0
            || b.top < 0
            || b.right >= self.map.width as i32
            || b.bottom >= self.map.height as i32
        {
            return false;
        }
        if d.flyer {
            return true;
        }
        self.map.walk.rect_walkable(&b)
            && !self
                .units
                .iter()
                .any(|u| u.alive && !u.d.flyer && u.bbox().intersects(&b))
    }

    /// Places a new unit of `t` for player `p` (0 or 1) at the free spot nearest pixel
    /// (x, y) (searching outward in 8 px rings up to 512 px); its id, or None when nothing
    /// fits or `p` is not 0 or 1.
    pub fn spawn(&mut self, p: PlayerId, t: UnitType, x: i32, y: i32) -> Option<UnitId> {
        if p > 1 {
            return None;
        }
        let (fx, fy) = self.free_spot(t, x, y)?;
        let d = t.data();
        let id = self.units.len() as UnitId + 1;
        let rank = self.spawned[p as usize];
        self.spawned[p as usize] += 1;
        self.units.push(Unit {
            id,
            ty: t,
            d,
            player: p,
            alive: true,
            x: fx * 256 + 128,
            y: fy * 256 + 128,
            heading: if p == 0 { 0 } else { 128 },
            travel: if p == 0 { 0 } else { 128 },
            speed: 0,
            slide: 0,
            vx: 0,
            vy: 0,
            hp: d.hp * 256,
            shields: d.shields * 256,
            cooldown: 0,
            anim: 0,
            anim_target: 0,
            streak: false,
            order: Order::Idle,
            order_target: None,
            order_pos: None,
            patrol_from: None,
            auto_target: None,
            answering: false,
            path: Vec::new(),
            path_i: 0,
            path_goal: None,
            stuck: 0,
            collisions: 0,
            planned_at: 0,
            detour: (0, 0),
            need: clearance_needed(d),
            // Phases from the unit's rank in its side, so that a side's units do not all
            // decide on one frame and neither side decides before the other.
            order_timer: (rank % (ORDER_PERIOD as u32 + 1)) as u8,
            legs: Legs::Stay,
            next_scan: rank % ACQUIRE_PERIOD,
            aim: None,
            start_pending: false,
            start_delay: 0,
            walking: false,
            walk_phase: 0,
        });
        self.alive[p as usize] += 1;
        self.sight_fresh = false;
        let u = self.units.last().expect("just pushed");
        let (ux, uy) = u.px();
        let bbox = u.bbox();
        if !d.flyer {
            self.near_slack = self.near_slack.max(near_slack(d));
        }
        self.box_ver.push(0);
        self.blocked.push(None);
        self.slim.push(Slim {
            bbox,
            x: ux,
            y: uy,
            sight: d.sight,
            player: p,
            alive: true,
            flyer: d.flyer,
        });
        Some(id)
    }

    fn free_spot(&self, t: UnitType, x: i32, y: i32) -> Option<(i32, i32)> {
        if self.fits(t, x, y) {
            return Some((x, y));
        }
        for r in 1..=64 {
            let s = r * 8;
            let mut best: Option<(i32, i32, i64)> = None;
            for k in -r..=r {
                for (dx, dy) in [(k * 8, -s), (k * 8, s), (-s, k * 8), (s, k * 8)] {
                    if self.fits(t, x + dx, y + dy) {
                        let dist = (dx as i64).pow(2) + (dy as i64).pow(2);
                        if best.is_none_or(|b| dist < b.2) {
                            best = Some((x + dx, y + dy, dist));
                        }
                    }
                }
            }
            if let Some((bx, by, _)) = best {
                return Some((bx, by));
            }
        }
        None
    }

    /// Applies one command of player `p`; commands for dead, unknown or foreign units are
    /// ignored and counted. A new order cancels an attack animation in progress (the shot
    /// is lost, as in BW), except a one-frame attack (see `fires_regardless`).
    pub fn apply(&mut self, p: PlayerId, c: &Command) {
        let Some(i) = self
            .alive_slot(c.unit())
            .filter(|&i| self.units[i].player == p)
        else {
            self.ignored_commands += 1;
            return;
        };
        if let Command::Attack { target, .. } = *c
            && self.alive_slot(target).is_none()
        {
            self.ignored_commands += 1;
            return;
        }
        let (w, h) = (self.map.width as i32 - 1, self.map.height as i32 - 1);
        let u = &mut self.units[i];
        if u.d.building
            && !matches!(
                c,
                Command::Attack { .. } | Command::Stop { .. } | Command::Hold { .. }
            )
        {
            self.ignored_commands += 1;
            return;
        }
        if !fires_regardless(u) {
            u.anim = 0;
            u.streak = false;
        }
        u.auto_target = None;
        u.answering = false;
        u.order_target = None;
        u.order_pos = None;
        u.patrol_from = None;
        u.path_goal = None;
        u.aim = None;
        // A new order runs at once (OpenBW `set_unit_order` … `order_process_timer = 0`).
        u.order_timer = 0;
        // A player's move, attack-move, attack or patrol (OpenBW `action_order`, not
        // `action_stop` or `action_hold_position`) delays the next start from rest of a
        // unit moved by its animation script (see `START_DELAY_MAX`).
        if u.d.iscript_movement() && !matches!(c, Command::Stop { .. } | Command::Hold { .. }) {
            u.start_pending = true;
        }
        match *c {
            Command::Move { x, y, .. } => {
                u.order = Order::Move;
                u.order_pos = Some((x.clamp(0, w), y.clamp(0, h)));
            }
            Command::AttackMove { x, y, .. } => {
                u.order = Order::AttackMove;
                u.order_pos = Some((x.clamp(0, w), y.clamp(0, h)));
            }
            Command::Attack { target, .. } => {
                u.order = Order::AttackUnit;
                u.order_target = Some(target);
            }
            Command::Stop { .. } => u.order = Order::Idle,
            Command::Hold { .. } => u.order = Order::Hold,
            Command::Patrol { x, y, .. } => {
                u.order = Order::Patrol;
                u.order_pos = Some((x.clamp(0, w), y.clamp(0, h)));
                u.patrol_from = Some(u.px());
            }
        }
    }

    /// Advances one frame: applies both players' commands, then updates every unit.
    pub fn step(&mut self, commands: [&[Command]; 2]) {
        for (p, cs) in commands.iter().enumerate() {
            for c in cs.iter() {
                self.apply(p as PlayerId, c);
            }
        }
        self.grid.clear();
        // `slim` holds every unit's centre in pixels (kept in step with `units`).
        for (i, u) in self.slim.iter().enumerate() {
            if u.alive {
                self.grid.insert(i as u32, u.x, u.y);
            }
        }
        self.grid.build();
        // Simplification: BW updates units in one fixed list order; here each frame goes
        // through the slots ascending or descending, as a coin seeded by the world's seed
        // and the frame says, so that neither side of a symmetric fight moves first on the
        // frames that decide it (with a fixed order, 50 vs 50 Dragoons went ~80 % to
        // player 0; alternating by frame parity, a mirrored 6 vs 6 went to whichever side
        // the parity of its first shot favoured).
        let n = self.units.len();
        let ascending = splitmix64(self.order_salt ^ u64::from(self.frame)) & 1 == 0;
        for k in 0..n {
            let i = if ascending { k } else { n - 1 - k };
            if self.units[i].alive {
                self.update(i);
            }
        }
        self.resolve_shots();
        self.frame += 1;
        // Small worlds: observe_into's direct scan is as cheap.
        if self.slim.len() > SIGHT_CACHE_MIN {
            self.update_sight();
        } else {
            self.sight_fresh = false;
        }
    }

    /// Works out which enemies each player without full vision sees now (the same rule as
    /// [`World::seen_by`], with the last frame's seer tried first and a bounding box of
    /// the player's sight to rule out far enemies at once), for [`World::observe_into`].
    fn update_sight(&mut self) {
        let n = self.slim.len();
        self.seen.clear();
        self.seen.resize(n, 0);
        self.seer.resize(n, [u32::MAX; 2]);
        for p in 0..2usize {
            if self.full_vision[p] {
                continue;
            }
            let pl = p as PlayerId;
            // Centres of p's units, grown by the largest sight: nothing outside is seen.
            let (mut x0, mut y0, mut x1, mut y1, mut sight) =
                (i32::MAX, i32::MAX, i32::MIN, i32::MIN, 0);
            for u in self.slim.iter().filter(|u| u.alive && u.player == pl) {
                (x0, y0) = (x0.min(u.x), y0.min(u.y));
                (x1, y1) = (x1.max(u.x), y1.max(u.y));
                sight = sight.max(u.sight);
            }
            if x0 > x1 {
                continue; // no living unit: sees nothing
            }
            let slim = &self.slim;
            for (s, t) in slim.iter().enumerate() {
                if !t.alive
                    || t.player == pl
                    || t.x < x0 - sight
                    || t.x > x1 + sight
                    || t.y < y0 - sight
                    || t.y > y1 + sight
                {
                    continue;
                }
                let sees = |u: &Slim| {
                    if !u.alive || u.player != pl {
                        return false;
                    }
                    let (dx, dy) = (u.x - t.x, u.y - t.y);
                    // approx_distance ≥ 59/64 of the larger axis: a cheap rejection.
                    if dx.abs().max(dy.abs()) as i64 * 59 > u.sight as i64 * 64 {
                        return false;
                    }
                    approx_distance(dx, dy) <= u.sight
                };
                let hint = self.seer[s][p] as usize;
                let seen = if hint < n && sees(&slim[hint]) {
                    true
                } else if let Some(k) = slim.iter().position(sees) {
                    self.seer[s][p] = k as u32;
                    true
                } else {
                    false
                };
                if seen {
                    self.seen[s] |= 1 << p;
                }
            }
        }
        self.sight_fresh = true;
    }

    fn update(&mut self, i: usize) {
        let u = &mut self.units[i];
        // Regeneration (shields for Protoss, hit points for Zerg), 1/256 per frame.
        if u.d.shields > 0 {
            u.shields = (u.shields + SHIELD_REGEN_256).min(u.d.shields * 256);
        }
        if u.d.race == Race::Zerg {
            u.hp = (u.hp + ZERG_REGEN_256).min(u.d.hp * 256);
        }
        let weapon_ready_now = u.cooldown == 1;
        if u.cooldown > 0 {
            u.cooldown -= 1;
        }
        if u.anim > 0 {
            u.anim -= 1;
            let t = u.anim_target;
            if u.anim == 0 {
                self.fire(i, t);
            }
            self.move_unit(i, Legs::Stay);
            return;
        }
        let legs = if self.order_due(i, weapon_ready_now) {
            let legs = self.decide(i);
            self.units[i].legs = legs;
            legs
        } else {
            self.units[i].legs
        };
        self.move_unit(i, legs);
    }

    /// Whether the main order of slot `i` runs this frame (OpenBW `execute_main_order`):
    /// on every 9th frame of its order timer, and at once when the weapon's cooldown has
    /// just ended (`attack_unit_fire_weapon` … `order_process_timer = 0`), every frame
    /// while it turns to fire or faces a target with a ready weapon
    /// (`attack_unit_move_in_range`), and for Zerglings every
    /// frame while the weapon is ready (`update_unit_values`). Between runs the legs keep
    /// doing what the last run asked.
    fn order_due(&mut self, i: usize, weapon_ready_now: bool) -> bool {
        // A target that died ends the order's wait too (BW clears orders on a dead target).
        let u = &self.units[i];
        let dead = |t: Option<UnitId>| t.is_some_and(|t| self.alive_slot(t).is_none());
        let lost = dead(u.auto_target) || dead(u.order_target);
        let u = &mut self.units[i];
        let timer_due = if u.order_timer == 0 {
            u.order_timer = ORDER_PERIOD;
            true
        } else {
            u.order_timer -= 1;
            false
        };
        timer_due
            || lost
            || weapon_ready_now
            || (u.ty == UnitType::ZergZergling && u.cooldown == 0)
            || matches!(u.legs, Legs::Face(dir) if u.cooldown == 0 || !in_attack_angle(u.heading, dir))
    }

    /// The target a unit keeps or acquires: its current one while alive and within
    /// `keep` px (an attacker it answers: within its sight), else the best enemy whose box
    /// is within `reach` px of its own (enemies that can shoot back first, then the
    /// nearest centre, then the lowest id: OpenBW `find_acquire_target`). A kept target
    /// out of weapon range gives way to an enemy within `reach` whose centre is nearer
    /// (OpenBW `attack_unit_reacquire_target`: an AI-acquired target out of range is
    /// dropped for another within the seek range).
    fn keep_or_acquire(&mut self, i: usize, reach: i32, keep: i32) -> Option<usize> {
        let me = &self.units[i];
        let mb = me.bbox();
        let mut kept = None;
        if let Some(t) = me.auto_target.and_then(|t| self.alive_slot(t)) {
            let o = &self.units[t];
            let d = box_distance(&mb, &o.bbox());
            let keep = if me.answering {
                keep.max(me.d.sight)
            } else {
                keep
            };
            if me.can_hit(o) && d <= keep {
                if d <= me.range() {
                    return Some(t);
                }
                kept = Some((t, centre_distance(me, o)));
            }
        }
        // Units without a target scan for one every ACQUIRE_PERIOD frames, phased by their
        // rank in their side (OpenBW's `main_order_timer`); one that just lost its target
        // scans at once, and one whose target is out of range looks for a nearer one.
        if kept.is_none() {
            if me.auto_target.is_none() && self.frame < me.next_scan {
                return None;
            }
            self.units[i].next_scan = self.frame + ACQUIRE_PERIOD;
        }
        let me = &self.units[i];
        let margin = reach + 32;
        let mut best: Option<(bool, i32, UnitId, usize)> = None;
        self.grid.for_each_in(
            mb.left - margin,
            mb.top - margin,
            mb.right + margin,
            mb.bottom + margin,
            |s| {
                let so = &self.slim[s as usize];
                if !so.alive || so.player == me.player {
                    return;
                }
                let (gx, gy) = box_gaps(&mb, &so.bbox);
                // approx_distance ≥ 59/64 of the larger gap: a cheap rejection.
                if gx.max(gy) as i64 * 59 > reach as i64 * 64 {
                    return;
                }
                let d = approx_distance(gx, gy);
                if d > reach {
                    return;
                }
                let o = &self.units[s as usize];
                if !me.can_hit(o) {
                    return;
                }
                let key = (!o.can_hit(me), centre_distance(me, o), o.id, s as usize);
                if best.is_none_or(|b| (key.0, key.1, key.2) < (b.0, b.1, b.2)) {
                    best = Some(key);
                }
            },
        );
        if let Some((t, d)) = kept
            && best.is_none_or(|b| b.1 >= d)
        {
            return Some(t);
        }
        let found = best.map(|b| b.3);
        let id = found.map(|t| self.units[t].id);
        let u = &mut self.units[i];
        u.auto_target = id;
        u.answering = false;
        found
    }

    /// Slot `victim` was hit by slot `attacker` (OpenBW `on_unit_damage`): the victim and
    /// each ally whose box meets the square of ±`HELP_RANGE` px around the victim's centre
    /// take the attacker as their target if they can hit it and
    /// `on_hit_should_change_target` says so: they have no live target they can hit, or
    /// the attacker is within weapon range and the old target is not. Only the orders
    /// that use an acquired target (idle, attack-move, patrol, hold) are touched.
    fn call_for_help(&mut self, attacker: usize, victim: usize) {
        let (vx, vy) = (self.slim[victim].x, self.slim[victim].y);
        let square = Rect::new(
            vx - HELP_RANGE,
            vy - HELP_RANGE,
            vx + HELP_RANGE,
            vy + HELP_RANGE,
        );
        let vp = self.units[victim].player;
        let (aid, ab) = (self.units[attacker].id, self.units[attacker].bbox());
        let mut helpers = std::mem::take(&mut self.helpers);
        helpers.clear();
        // The tests on the packed boxes first: most units of the square are not helpers.
        let slim = &self.slim;
        self.grid.for_each_in(
            vx - HELP_RANGE - 32,
            vy - HELP_RANGE - 32,
            vx + HELP_RANGE + 32,
            vy + HELP_RANGE + 32,
            |s| {
                let o = &slim[s as usize];
                if o.alive && o.player == vp && o.bbox.intersects(&square) {
                    helpers.push(s);
                }
            },
        );
        for &s in &helpers {
            let s = s as usize;
            let u = &self.units[s];
            if !matches!(
                u.order,
                Order::Idle | Order::AttackMove | Order::Patrol | Order::Hold
            ) || !u.can_hit(&self.units[attacker])
                || u.auto_target == Some(aid)
            {
                continue;
            }
            let ub = u.bbox();
            let in_range = |b: &Rect| box_distance(&ub, b) <= u.range();
            let keep_old = u
                .auto_target
                .and_then(|t| self.alive_slot(t))
                .filter(|&t| u.can_hit(&self.units[t]))
                .is_some_and(|t| in_range(&self.units[t].bbox()) || !in_range(&ab));
            if keep_old {
                continue;
            }
            let u = &mut self.units[s];
            u.auto_target = Some(aid);
            u.answering = true;
        }
        self.helpers = helpers;
    }

    fn decide(&mut self, i: usize) -> Legs {
        let u = &self.units[i];
        match u.order {
            Order::Idle => {
                if u.d.weapon.is_none() {
                    return Legs::Stay;
                }
                // OpenBW `order_PlayerGuard`: acquire within the seek range and chase it
                // (buildings cannot chase); an attacker it answers comes as its target.
                let reach = u.d.acquisition_range();
                let chase = !u.d.building;
                match self.keep_or_acquire(i, reach, reach + CHASE_LEASH) {
                    Some(t) => self.engage(i, t, chase),
                    None => Legs::Stay,
                }
            }
            Order::Move => match u.order_pos {
                Some((x, y)) => Legs::Goto { x, y, arrive: true },
                None => Legs::Stay,
            },
            Order::Hold => {
                // OpenBW `order_HoldPosition`: stop, then fire at what comes within
                // weapon range (`try_attack_something`), never chasing.
                if u.d.weapon.is_none() {
                    return Legs::Stay;
                }
                let range = u.range();
                match self.keep_or_acquire(i, range, range) {
                    Some(t) => self.engage(i, t, false),
                    None => Legs::Stay,
                }
            }
            Order::AttackMove | Order::Patrol => {
                if u.d.weapon.is_some() {
                    let reach = u.d.acquisition_range();
                    if let Some(t) = self.keep_or_acquire(i, reach, reach + CHASE_LEASH) {
                        return self.engage(i, t, true);
                    }
                }
                match self.units[i].order_pos {
                    Some((x, y)) => Legs::Goto { x, y, arrive: true },
                    None => Legs::Stay,
                }
            }
            Order::AttackUnit => {
                let t = u.order_target.and_then(|t| self.alive_slot(t));
                match t {
                    Some(t) if u.can_hit(&self.units[t]) => self.engage(i, t, true),
                    _ => {
                        let u = &mut self.units[i];
                        u.order = Order::Idle;
                        u.order_target = None;
                        Legs::Stay
                    }
                }
            }
        }
    }

    /// Attacks target slot `t`: fire when in range, facing it and the weapon is ready;
    /// otherwise chase it (when `chase`) or let it go. As in OpenBW's
    /// `attack_unit_move_in_range`, a moving unit with acceleration counts as in range up
    /// to its halt distance further (`unit_target_movement_range`: unless the target moves
    /// within 45° of its own direction) and stops there, sliding; `unit_can_fire_weapon`
    /// then fires only within the weapon's range and attack angle.
    fn engage(&mut self, i: usize, t: usize, chase: bool) -> Legs {
        let (tx, ty) = self.units[t].px();
        let tb = self.units[t].bbox();
        let tid = self.units[t].id;
        let (t_moving, t_travel) = (self.units[t].speed > 0, self.units[t].travel);
        let u = &mut self.units[i];
        let w = u.d.weapon.expect("engage needs a weapon");
        let d = box_distance(&u.bbox(), &tb);
        let movement_range = if u.speed == 0
            || (t_moving && direction_delta(t_travel, u.travel).abs() <= WALK_ANGLE)
        {
            0
        } else {
            halt_distance(u) >> 8
        };
        if d <= w.max_range + movement_range && d >= w.min_range {
            let (ux, uy) = u.px();
            let dir = direction_of((tx - ux) as i64, (ty - uy) as i64);
            if u.cooldown == 0 && d <= w.max_range && in_attack_angle(u.heading, dir) {
                u.anim = if u.streak {
                    u.d.attack_frames_repeat
                } else {
                    u.d.attack_frames_first
                }
                .max(1);
                u.anim_target = tid;
                // BW starts the weapon cooldown with the attack, not when the shot lands:
                // shots are `cooldown + jitter` frames apart (Dragoon 29–32), and a shot
                // cancelled inside its animation still costs the cooldown.
                u.cooldown = jittered_cooldown(w.cooldown, &mut self.rng);
            }
            Legs::Face(dir)
        } else if chase && !u.d.building {
            u.streak = false;
            // The move target follows the target at most every REAIM_PERIOD frames.
            let frame = self.frame;
            let (x, y) = match u.aim {
                Some((a, p, at)) if a == tid && frame < at + REAIM_PERIOD => p,
                _ => {
                    u.aim = Some((tid, (tx, ty), frame));
                    (tx, ty)
                }
            };
            Legs::Goto {
                x,
                y,
                arrive: false,
            }
        } else {
            u.auto_target = None;
            Legs::Stay
        }
    }

    /// The weapon of slot `i` fires at unit `target` (the end of the attack animation):
    /// a bullet that lands after its flight time (`Bullet::flight_frames` for the centres'
    /// distance now: the grenade flies to where the target is, the Phase Disruptor
    /// follows it, which the time at firing approximates to a frame or two) and misses
    /// 1 shot in 256. Simplifications: radial splash (Archon, Firebat) uses BW's
    /// 100/50/25 % radii once per attack; line splash (Lurker) and bounces (Mutalisk) hit
    /// the main target only. The Firebat's three flames (`hits` 3) put two hits on the
    /// main target, as usually connect in BW.
    fn fire(&mut self, i: usize, target: UnitId) {
        let Some(t) = self.alive_slot(target) else {
            self.units[i].streak = false;
            return;
        };
        let Some(w) = self.units[i].d.weapon else {
            return;
        };
        self.units[i].streak = true;
        let bullet = Bullet::of(w.name);
        let ((ax, ay), (tx, ty)) = (self.units[i].px(), self.units[t].px());
        let lands = self.frame + bullet.flight_frames(approx_distance(tx - ax, ty - ay));
        // BW rolls `rand & 0xff` and hits above the miss chance (0 on open ground).
        let missed = bullet.can_miss() && self.rng.next_u32() & 0xff == 0;
        self.shots.push(Shot {
            attacker: i as u32,
            target: t as u32,
            lands,
            missed,
        });
    }

    /// Lands the bullets due this frame, in firing order, once every unit has been updated
    /// (OpenBW `update_bullets` after `update_units`): a unit killed this frame has still
    /// fired if its animation ended this frame, so the slot order of the update gives
    /// neither side the first shot. A bullet whose target died on the way is wasted.
    fn resolve_shots(&mut self) {
        let mut shots = std::mem::take(&mut self.shots);
        let frame = self.frame;
        shots.retain(|s| {
            if s.lands > frame {
                return true;
            }
            if !s.missed {
                self.land(s.attacker as usize, s.target as usize);
            }
            false
        });
        self.shots = shots;
    }

    /// One shot of slot `i` lands on slot `t` (hits and splash).
    fn land(&mut self, i: usize, t: usize) {
        if !self.units[t].alive {
            return; // killed by an earlier shot of this frame: wasted
        }
        let d = self.units[i].d;
        let Some(w) = d.weapon else { return };
        let hits = match w.splash {
            Splash::EnemyRadial { .. } => d.hits.clamp(1, 2),
            _ => d.hits.max(1),
        };
        for _ in 0..hits {
            if !self.units[t].alive {
                break;
            }
            self.damage(i, t, w.damage * 256);
        }
        if self.units[i].alive && self.units[i].player != self.units[t].player {
            self.call_for_help(i, t);
        }
        let radii = match w.splash {
            Splash::Radial {
                inner,
                medium,
                outer,
            } => Some((inner, medium, outer, false)),
            Splash::EnemyRadial {
                inner,
                medium,
                outer,
            } => Some((inner, medium, outer, true)),
            _ => None,
        };
        if let Some((inner, medium, outer, enemy_only)) = radii {
            let (cx, cy) = self.units[t].px();
            let me = self.units[i].player;
            for s in 0..self.units.len() {
                let o = &self.units[s];
                if s == i || s == t || !o.alive || (enemy_only && o.player == me) {
                    continue;
                }
                let (ox, oy) = o.px();
                let dist = approx_distance(ox - cx, oy - cy);
                let share = if dist <= inner {
                    256
                } else if dist <= medium {
                    128
                } else if dist <= outer {
                    64
                } else {
                    continue;
                };
                self.damage(i, s, w.damage * share);
            }
        }
    }

    /// One hit of `damage_256` from slot `a` on slot `t`; deaths update the scores.
    fn damage(&mut self, a: usize, t: usize, damage_256: i32) {
        let w = self.units[a].d.weapon.expect("damage needs a weapon");
        let ap = self.units[a].player;
        let v = &mut self.units[t];
        let o = hit_damage(damage_256, w.damage_type, v.d.size, v.d.armor, v.shields);
        v.shields -= o.shield_damage;
        v.hp -= o.hp_damage;
        if v.hp <= 0 {
            v.hp = 0;
            v.alive = false;
            self.slim[t].alive = false;
            v.anim = 0;
            let vp = v.player;
            if vp != ap {
                self.score[ap as usize & 1].kills += 1;
            }
            self.score[vp as usize & 1].losses += 1;
            self.alive[vp as usize & 1] -= 1;
            self.box_ver[t] = self.box_ver[t].wrapping_add(1);
        }
    }

    /// Moves slot `i` one frame: turning, acceleration, path following, collisions.
    fn move_unit(&mut self, i: usize, legs: Legs) {
        let u = &self.units[i];
        if u.d.building || u.d.top_speed_256 == 0 {
            if let Legs::Face(dir) = legs {
                let u = &mut self.units[i];
                turn_legs(u, dir);
            }
            return;
        }
        let walk = matches!(legs, Legs::Goto { .. });
        let wait = walk && self.waits_to_start(i);
        self.units[i].walking = walk;
        if !walk {
            self.units[i].walk_phase = 0;
        }
        if wait {
            return;
        }
        let u = &self.units[i];
        let accel = u.d.acceleration.max(1);
        let top = u.d.top_speed_256;
        let flingy = accel > 1;
        let mut step_limit = i32::MAX;
        let mut arrived = false;
        // The goal the order ends at, when this leg reaches it (pixels).
        let mut goal = None;
        let target_dir = match legs {
            Legs::Stay | Legs::Face(_) => None,
            Legs::Goto { x, y, arrive } => {
                let (wx, wy, last) = self.waypoint(i, (x, y));
                let u = &self.units[i];
                let (dx, dy) = (wx * 256 + 128 - u.x, wy * 256 + 128 - u.y);
                let dist = approx_distance(dx, dy);
                // Arrived; or blocked on the last leg for long (the goal is crowded, as
                // when a group walks to one point): the order is done there too.
                if last
                    && arrive
                    && (dist <= u.speed.max(accel).max(256) || u.stuck >= GIVE_UP_FRAMES)
                {
                    arrived = true;
                }
                if last && arrive {
                    step_limit = dist;
                    goal = Some((x, y));
                }
                if dist == 0 {
                    None
                } else {
                    Some((direction_of(dx as i64, dy as i64), dist, last && arrive))
                }
            }
        };
        let u = &mut self.units[i];
        if arrived {
            at_move_target(u);
        }
        match (legs, target_dir) {
            (Legs::Face(dir), _) if !flingy => {
                turn_legs(u, dir);
                u.speed = 0;
            }
            (Legs::Face(dir), _) => step_limit = stand_flingy(u, Some(dir)),
            (_, Some((dir, dist, braking))) => {
                u.slide = 0;
                // A detour around a unit veers off the direction of travel for a while.
                let dir = if u.detour.1 > 0 {
                    u.detour.1 -= 1;
                    (dir + DETOUR_ANGLE * u.detour.0 as i32).rem_euclid(256)
                } else {
                    dir
                };
                turn_legs(u, dir);
                if flingy {
                    // Accelerate to top speed; brake when the goal is within the halt
                    // distance (OpenBW `update_current_speed_towards_waypoint`), keeping at
                    // least one step of acceleration so the unit creeps in.
                    if braking && dist <= halt_distance(u) {
                        u.speed = (u.speed - accel).max(accel);
                    } else {
                        u.speed = (u.speed + accel).min(top);
                    }
                } else {
                    // The animation runs on while the unit turns in place, so a turn
                    // spends the steps of its frames (OpenBW sets the speed to 0 when
                    // the heading is 45° or more off).
                    let stride = walk_step(u, top);
                    u.speed = if direction_delta(u.heading, dir).abs() >= WALK_ANGLE {
                        0
                    } else {
                        stride
                    };
                }
            }
            _ if flingy => step_limit = stand_flingy(u, None),
            _ => u.speed = 0,
        }
        let step = u.speed.min(step_limit);
        if step == 0 {
            u.vx = 0;
            u.vy = 0;
            u.speed = if u.slide > 0 { 0 } else { u.speed };
            u.slide = 0;
            return;
        }
        let dx = (step as i64 * cos65536(u.travel) as i64 / 65536) as i32;
        let dy = (step as i64 * sin65536(u.travel) as i64 / 65536) as i32;
        let step_taken = self.step_or_resolve(i, dx, dy, goal);
        let u = &mut self.units[i];
        if step_taken == Step::Moved {
            u.stuck = 0;
            // OpenBW `movement_UM_FollowPath`: a frame that moves brings the collision
            // counter down to 2, then by one per frame.
            u.collisions = if u.collisions > 2 {
                2
            } else {
                u.collisions.saturating_sub(1)
            };
            if u.slide > 0 {
                u.slide -= step;
                if u.slide == 0 {
                    u.speed = 0; // at the halt point: at rest
                }
            }
            return;
        }
        u.vx = 0;
        u.vy = 0;
        u.stuck = u.stuck.saturating_add(1);
        u.collisions = u.collisions.saturating_add(1);
        match step_taken {
            // Waiting for the unit ahead to walk on: at rest until the way is free
            // (OpenBW `movement_UM_WaitFree` sets the next speed to 0).
            Step::Wait => {
                u.speed = 0;
                u.slide = 0;
            }
            _ if u.slide > 0 => {
                // A slide that runs into something ends there.
                u.slide = 0;
                u.speed = 0;
            }
            _ if u.d.acceleration > 1 => u.speed /= 2, // bumping into something costs momentum
            _ => {}
        }
        if step_taken == Step::GiveUp {
            at_move_target(u);
        }
    }

    /// Moves ground or air slot `i` by (dx, dy) (1/256 px), or, when a unit blocks the
    /// straight step, does what BW's `movement_UM_FixCollision` chooses for that blocker
    /// (see `collision_response`); terrain, the map edge and units that give no cause to
    /// wait or stop go to the search around them (`try_move`). `goal` is the point the
    /// order ends at when this step is on its last leg (pixels).
    fn step_or_resolve(&mut self, i: usize, dx: i32, dy: i32, goal: Option<(i32, i32)>) -> Step {
        let mut gathered = false;
        if !self.units[i].d.flyer && (dx, dy) != (0, 0) {
            let blocker;
            (blocker, gathered) = self.straight_step_blocker(i, dx, dy);
            match blocker {
                None => {
                    self.apply_step(i, dx, dy);
                    self.blocked[i] = None;
                    return Step::Moved;
                }
                Some(b) if b != NO_BLOCKER => match self.collision_response(i, b as usize, goal) {
                    Step::Blocked => {}
                    other => return other,
                },
                Some(_) => {}
            }
        }
        if self.try_move(i, dx, dy, gathered) {
            Step::Moved
        } else {
            Step::Blocked
        }
    }

    /// What blocks the straight step (dx, dy) (1/256 px) of ground slot `i`: `None` when
    /// it is free, `NO_BLOCKER` for terrain or the map edge, else the blocking slot. A
    /// step found blocked last frame with the same inputs and an unmoved blocker is read
    /// from `BlockedStep` (its first candidate is the straight step). Also whether the
    /// units near it were gathered into `World::near` for it (no cache hit).
    fn straight_step_blocker(&mut self, i: usize, dx: i32, dy: i32) -> (Option<u32>, bool) {
        let u = &self.units[i];
        if let Some(b) = &self.blocked[i]
            && (b.x, b.y, b.dx, b.dy) == (u.x, u.y, dx, dy)
            && (b.travel, b.speed) == (u.travel, u.speed)
            && (b.blockers[0].0 == NO_BLOCKER
                || self.box_ver[b.blockers[0].0 as usize] == b.blockers[0].1)
        {
            return (Some(b.blockers[0].0), false);
        }
        let mut near = std::mem::take(&mut self.near);
        self.gather_near(i, &mut near);
        let u = &self.units[i];
        let mover = Mover::new(u, &self.map);
        let blocker = mover.blocker(&self.terrain, &self.map, dx, dy, &near);
        self.near = near;
        (blocker, true)
    }

    /// BW's choice for ground slot `i` whose straight step slot `b` blocks (OpenBW
    /// `movement_UM_FixCollision`, reduced to the emulator's three ways out):
    /// - `GiveUp`: `b` stands on the goal the order ends at (`goal`, pixels) and stays
    ///   there (at rest, walking to a goal that overlaps it, or blocked itself for
    ///   `GOAL_BLOCKER_FRAMES`): the move is done where the unit is (BW's state 2,
    ///   `set_unit_immovable` then `UM_AtMoveTarget`).
    /// - `Wait`: `b` is walking on, away from the unit or freely (at most 2 blocked
    ///   frames): the unit stands until the way is free, for at most `WAIT_FREE_FRAMES`
    ///   (BW's state 6, `UM_WaitFree`).
    /// - `Blocked`: anything else (a unit at rest, or one itself held up and coming this
    ///   way): the search around it (BW slides along it or repaths around the movers,
    ///   states 7, 5 and 4).
    fn collision_response(&self, i: usize, b: usize, goal: Option<(i32, i32)>) -> Step {
        let (u, o) = (&self.units[i], &self.units[b]);
        if let Some((gx, gy)) = goal {
            let ours = Rect::unit_box(u.ty, gx, gy);
            if self.slim[b].bbox.intersects(&ours) {
                let o_goal = if o.walking { o.order_pos } else { Some(o.px()) };
                let stays = o.collisions >= GOAL_BLOCKER_FRAMES
                    || o_goal
                        .is_some_and(|(ox, oy)| Rect::unit_box(o.ty, ox, oy).intersects(&ours));
                if stays {
                    return Step::GiveUp;
                }
            }
        }
        if u.collisions < WAIT_FREE_FRAMES && o.walking && (o.vx, o.vy) != (0, 0) {
            // Away: the blocker travels within 90° of the direction from the unit to it.
            let (ux, uy) = u.px();
            let (ox, oy) = o.px();
            let to = direction_of((ox - ux) as i64, (oy - uy) as i64);
            if o.collisions <= 2 || direction_delta(o.travel, to).abs() <= 64 {
                return Step::Wait;
            }
        }
        Step::Blocked
    }

    /// Whether slot `i`, asked to walk, waits this frame instead (BW's `UM_UIOrderDelay`):
    /// a unit setting off from rest with a player order's start delay pending draws
    /// 0..=`START_DELAY_MAX` frames from the world's stream, and stands (no step, no
    /// turn) until they are spent. A unit already walking (or waiting, or turning to
    /// walk) keeps the delay pending, as BW takes it only in `UM_StartPath`, which a
    /// unit enters from rest.
    fn waits_to_start(&mut self, i: usize) -> bool {
        let u = &self.units[i];
        if u.start_pending && !u.walking {
            let delay = self.rng.random_range(0..=START_DELAY_MAX);
            let u = &mut self.units[i];
            u.start_pending = false;
            u.start_delay = delay;
        }
        let u = &mut self.units[i];
        if u.start_delay == 0 {
            return false;
        }
        u.start_delay -= 1;
        true
    }

    /// The next waypoint toward pixel goal `g` (planning or replanning the path when the
    /// straight line is blocked) and whether it is the goal itself.
    fn waypoint(&mut self, i: usize, g: (i32, i32)) -> (i32, i32, bool) {
        let World {
            terrain,
            scratch,
            units,
            frame,
            ..
        } = self;
        waypoint(terrain, scratch, *frame, &mut units[i], g)
    }

    /// The boxes of the living ground units that slot `i` could touch this frame, into
    /// `out`; units it already overlaps (spawned on top of each other) are left out so
    /// that they may separate (and so is the unit itself: its box is `cb`).
    fn gather_near(&self, i: usize, out: &mut Vec<(Rect, u32)>) {
        out.clear();
        let u = &self.units[i];
        if u.d.flyer {
            return;
        }
        let cb = u.bbox();
        let step = (u.speed >> 8) + 2;
        let reach = Rect::new(
            cb.left - step,
            cb.top - step,
            cb.right + step,
            cb.bottom + step,
        );
        // Other units' centres lie within 22 px of their box edges and moved at most
        // ~10 px since the grid was built. The exact bound from the unit table
        // (`near_slack`) is tighter; the smaller of the two finds the same boxes.
        let m = step + (24 + CELL / 4).min(self.near_slack);
        let slim = &self.slim[..];
        self.grid
            .for_each_in(cb.left - m, cb.top - m, cb.right + m, cb.bottom + m, |s| {
                let o = &slim[s as usize];
                // The cheap box test first: most candidates are out of reach.
                if o.bbox.intersects(&reach) && o.alive && !o.flyer && !o.bbox.intersects(&cb) {
                    out.push((o.bbox, s));
                }
            });
    }

    /// Moves slot `i` by (dx, dy) (1/256 px) if free, else slides along an axis or turns
    /// 45° either way around the obstacle (90° once blocked for a while). As in BW
    /// (OpenBW's collision states move only the blocked unit), nothing is pushed aside.
    /// Returns whether it moved.
    ///
    /// A ground unit that tries the same step as last time, when it was blocked, while
    /// none of the units that blocked it has moved or died since, is blocked again
    /// without a search (see `BlockedStep`: the result is the same, only cheaper; the
    /// stuck units of a crowd were most of the work of a big fight).
    ///
    /// `gathered`: `World::near` already holds the units near slot `i` for this step (its
    /// straight step was just tested, and missed the cache, which it would miss here too).
    fn try_move(&mut self, i: usize, dx: i32, dy: i32, gathered: bool) -> bool {
        let u = &self.units[i];
        let wide = u.stuck >= 2;
        if !gathered
            && let Some(b) = &self.blocked[i]
            && (b.x, b.y, b.dx, b.dy) == (u.x, u.y, dx, dy)
            && (b.travel, b.speed, b.wide) == (u.travel, u.speed, wide)
            && b.blockers
                .iter()
                .all(|&(s, v)| s == NO_BLOCKER || self.box_ver[s as usize] == v)
        {
            return false;
        }
        let mut near = std::mem::take(&mut self.near);
        if !gathered {
            self.gather_near(i, &mut near);
        }
        let mut blockers = [(NO_BLOCKER, 0); 7];
        let moved = self.try_move_among(i, dx, dy, &near, &mut blockers);
        self.near = near;
        let u = &self.units[i];
        // The inputs are those of before the search (a failed one changes nothing).
        self.blocked[i] = if !moved && !u.d.flyer {
            Some(BlockedStep {
                x: u.x,
                y: u.y,
                dx,
                dy,
                travel: u.travel,
                speed: u.speed,
                wide,
                blockers,
            })
        } else {
            None
        };
        moved
    }

    /// Moves slot `i` by (dx, dy) (1/256 px), a step found free, keeping its box in
    /// `slim` and that box's version current.
    fn apply_step(&mut self, i: usize, dx: i32, dy: i32) {
        let u = &mut self.units[i];
        u.x += dx;
        u.y += dy;
        u.vx = dx;
        u.vy = dy;
        let (ux, uy) = u.px();
        let (old, new) = (self.slim[i].bbox, u.bbox());
        self.slim[i] = Slim {
            bbox: new,
            x: ux,
            y: uy,
            ..self.slim[i]
        };
        if old != new {
            self.box_ver[i] = self.box_ver[i].wrapping_add(1);
        }
    }

    /// Tries the candidate steps in order; on failure `blockers` holds, per candidate,
    /// the slot whose box blocked it and that box's version (see `BlockedStep`).
    fn try_move_among(
        &mut self,
        i: usize,
        dx: i32,
        dy: i32,
        near: &[(Rect, u32)],
        blockers: &mut [(u32, u32); 7],
    ) -> bool {
        let u = &self.units[i];
        let (h, s) = (u.travel, u.speed);
        let rot = |d: i32| {
            (
                (s as i64 * cos65536(h + d) as i64 / 65536) as i32,
                (s as i64 * sin65536(h + d) as i64 / 65536) as i32,
            )
        };
        let axis = if dx.abs() >= dy.abs() {
            [(dx, 0), (0, dy)]
        } else {
            [(0, dy), (dx, 0)]
        };
        // Blocked for a few frames (two units that want to pass each other): also try
        // sidestepping at right angles, keeping right first as two units meeting head-on
        // then step to opposite sides; a sidestep starts a short detour (see move_unit).
        let n = if u.stuck >= 2 { 7 } else { 5 };
        let mover = Mover::new(u, &self.map);
        let full = dx.abs() + dy.abs();
        // Worked out only when tried: most steps go through as the first candidate.
        let candidate = |k: usize| match k {
            0 => (dx, dy),
            1 | 2 => axis[k - 1],
            _ => rot([32, -32, 64, -64][k - 3]),
        };
        for (k, blocked_by) in blockers.iter_mut().enumerate().take(n) {
            let (cx, cy) = candidate(k);
            if (cx, cy) == (0, 0) || (cx.abs() + cy.abs()) * 4 < full {
                continue;
            }
            let blocker = mover.blocker(&self.terrain, &self.map, cx, cy, near);
            if let Some(b) = blocker {
                if b != NO_BLOCKER {
                    *blocked_by = (b, self.box_ver[b as usize]);
                }
            } else {
                let u = &mut self.units[i];
                if k >= 5 {
                    u.detour = (if k == 5 { 1 } else { -1 }, DETOUR_FRAMES);
                }
                self.apply_step(i, cx, cy);
                return true;
            }
        }
        false
    }

    fn state_of(&self, u: &Unit) -> UnitState {
        let (x, y) = u.px();
        let order_target = match u.order {
            Order::AttackUnit => u.order_target,
            _ => u.auto_target,
        };
        UnitState {
            id: u.id,
            unit_type: u.ty,
            player: u.player,
            x,
            y,
            vx: u.vx as f64 / 256.0,
            vy: u.vy as f64 / 256.0,
            angle: to_radians(u.heading),
            hp: (u.hp + 255) >> 8,
            shields: u.shields >> 8,
            cooldown: u.cooldown,
            attacking: u.anim > 0,
            order: u.order,
            order_target,
            order_position: u.order_pos.map(|(x, y)| Position::new(x, y)),
            visible: true,
        }
    }

    /// Whether any living unit of `p` sees slot `s` (sight range between centres).
    fn seen_by(&self, p: PlayerId, s: &Unit) -> bool {
        let (sx, sy) = s.px();
        self.slim
            .iter()
            .any(|u| u.alive && u.player == p && approx_distance(u.x - sx, u.y - sy) <= u.sight)
    }

    /// What player `p` sees now, into `out` (its buffers are reused: no allocation once
    /// they have grown). Own units always; enemies within sight range of an own unit
    /// (or all of them for a player with full vision).
    pub fn observe_into(&self, p: PlayerId, out: &mut Observation) {
        out.frame = self.frame;
        out.player = p;
        if !Arc::ptr_eq(&out.map, &self.map) {
            out.map = Arc::clone(&self.map);
        }
        out.own.clear();
        out.enemies.clear();
        out.score = self.score(p);
        let full = self.full_vision[p as usize & 1];
        let fresh = self.sight_fresh && p < 2;
        for (s, u) in self.units.iter().enumerate() {
            if !u.alive {
                continue;
            }
            if u.player == p {
                out.own.push(self.state_of(u));
            } else if full
                || if fresh {
                    self.seen[s] >> p & 1 != 0
                } else {
                    self.seen_by(p, u)
                }
            {
                out.enemies.push(self.state_of(u));
            }
        }
    }

    /// A 64-bit hash (FNV-1a) of the complete state of the world: frame, scores, the
    /// random stream, the bullets on their way and every unit's internal fields (1/256 px position, heading, speed,
    /// hit points, shields, cooldown, animation, orders, targets, path, detour). Two runs
    /// are bit-identical exactly when these agree every frame; tests pin it so that a
    /// speed-up cannot change a result unnoticed.
    pub fn fingerprint(&self) -> u64 {
        let mut h = Fnv64::new();
        h.u64(self.frame as u64);
        for s in &self.score {
            h.u64(s.kills as u64);
            h.u64(s.losses as u64);
        }
        h.u64(self.alive[0] as u64);
        h.u64(self.alive[1] as u64);
        h.u64(self.ignored_commands);
        // The stream's next draw stands for its state (a clone: the world is untouched).
        h.u64(Rng::next_u64(&mut self.rng.clone()));
        for s in &self.shots {
            h.u64(u64::from(s.attacker) << 32 | u64::from(s.target));
            h.u64(u64::from(s.lands) << 1 | u64::from(s.missed));
        }
        let opt = |h: &mut Fnv64, v: Option<UnitId>| h.u64(v.map_or(u64::MAX, |v| v as u64));
        let opt_pos = |h: &mut Fnv64, p: Option<(i32, i32)>| match p {
            Some((x, y)) => {
                h.i32(x);
                h.i32(y)
            }
            None => h.u64(u64::MAX),
        };
        for u in &self.units {
            h.u64(u.id as u64);
            h.u64(u.ty as u64);
            h.u64(u.player as u64);
            h.u64(u.alive as u64);
            for v in [
                u.x, u.y, u.heading, u.travel, u.speed, u.slide, u.vx, u.vy, u.hp, u.shields,
            ] {
                h.i32(v);
            }
            for v in [u.cooldown, u.anim, u.anim_target as i32] {
                h.i32(v);
            }
            h.u64(u.streak as u64);
            h.u64(u.order as u64);
            opt(&mut h, u.order_target);
            opt_pos(&mut h, u.order_pos);
            opt_pos(&mut h, u.patrol_from);
            opt(&mut h, u.auto_target);
            h.u64(u.path.len() as u64);
            for &p in &u.path {
                opt_pos(&mut h, Some(p));
            }
            h.u64(u.path_i as u64);
            opt_pos(&mut h, u.path_goal);
            h.u64(u.stuck as u64);
            h.u64(u.collisions as u64);
            h.u64(u.planned_at as u64);
            h.i32(u.detour.0 as i32);
            h.u64(u.detour.1 as u64);
            h.u64(
                u64::from(u.walk_phase) << 10
                    | u64::from(u.walking) << 9
                    | u64::from(u.start_pending) << 8
                    | u64::from(u.start_delay),
            );
        }
        h.finish()
    }

    /// What player `p` sees now (see [`World::observe_into`]).
    pub fn observe(&self, p: PlayerId) -> Observation {
        let mut o = Observation::default();
        self.observe_into(p, &mut o);
        o
    }
}

/// Whether a weapon facing `heading` bears on direction `dir` (both 1/256 circle): BW's
/// `unit_target_in_attack_angle` (OpenBW) compares the direction to the target with the
/// facing against the weapon's attack angle (16 for the ground weapons we model).
/// BW's approximate distance between the centres of two units, pixels: what target
/// acquisition ranks the enemies within reach by (OpenBW `find_acquire_target` scores
/// them by `xy_length` of the sprites' positions; whether one is within reach is the
/// distance between their boxes).
fn centre_distance(a: &Unit, b: &Unit) -> i32 {
    let ((ax, ay), (bx, by)) = (a.px(), b.px());
    approx_distance(bx - ax, by - ay)
}

fn in_attack_angle(heading: i32, dir: i32) -> bool {
    direction_delta(heading, dir).abs() <= ATTACK_ANGLE
}

/// Whether the attack unit `u` has started fires even if a new order comes now: a
/// one-frame attack (Vulture, Goliath, workers…) has its bullet out in the frame it
/// starts in BW, so only longer animations (Dragoon 7/3, Marine 8/6…) can be cancelled,
/// which loses the shot and not the cooldown.
fn fires_regardless(u: &Unit) -> bool {
    u.anim == 1 && u.d.attack_frames_first.max(u.d.attack_frames_repeat) <= 1
}

/// The unit is at its move target (or gave up on it): the order is done there, or a
/// patrol turns back (OpenBW `order_Patrol`); it runs again next frame.
fn at_move_target(u: &mut Unit) {
    u.order_timer = 0; // the order changes: it runs again next frame
    if u.order == Order::Patrol {
        std::mem::swap(&mut u.order_pos, &mut u.patrol_from);
        u.path_goal = None;
    } else {
        // The order is done (units with acceleration slide to a halt).
        u.order = Order::Idle;
        u.order_pos = None;
    }
}

/// Turns unit `u` one frame toward direction `dir` (1/256 circle), as OpenBW does: the
/// facing turns at the full flingy.dat turn rate (`update_unit_heading`); the direction
/// of travel turns at half of it for units with acceleration and at the full rate for
/// units that walk by animation (`unit_turn_rate`). A unit with acceleration keeps its
/// direction of travel at rest and turns it from there when it sets off
/// (`set_desired_velocity_direction` turns `next_velocity_direction` from its old value).
fn turn_legs(u: &mut Unit, dir: i32) {
    u.heading = turn_towards(u.heading, dir, u.d.facing_turn_rate());
    if u.d.iscript_movement() {
        u.travel = u.heading;
    } else {
        u.travel = turn_towards(u.travel, dir, u.d.travel_turn_rate());
    }
}

/// The step of a unit walking by animation this frame, 1/256 px, advancing its walk
/// cycle: the cycle's `move N` for this frame (OpenBW `opc_move`, which moves the unit N
/// pixels on one frame; the walking speed is the loop's pixels over its frames), or
/// `top` for a type without a cycle.
fn walk_step(u: &mut Unit, top: i32) -> i32 {
    let cycle = u.d.walk_cycle;
    if cycle.is_empty() {
        return top;
    }
    let step = cycle[u.walk_phase as usize % cycle.len()] * 256;
    u.walk_phase = ((u.walk_phase as usize + 1) % cycle.len()) as u8;
    step
}

/// How far unit `u` slides when it stops now, 1/256 px (OpenBW `unit_halt_distance`):
/// flingy.dat's halt distance at top speed, v² / 2a below it, and 0 for units that walk
/// by animation (they stop at once).
fn halt_distance(u: &Unit) -> i32 {
    if u.speed == 0 || u.d.iscript_movement() {
        0
    } else if u.speed == u.d.top_speed_256 {
        u.d.halt_distance
    } else {
        (u.speed as i64 * u.speed as i64 / (2 * u.d.acceleration.max(1) as i64)) as i32
    }
}

/// One frame of standing for unit `u` with acceleration, facing direction `face` if
/// given; returns how far it may move this frame, 1/256 px. A moving unit slides on to
/// its halt point, one halt distance ahead (OpenBW `stop_flingy`), slowing when the
/// point is within its halt distance and speeding up otherwise
/// (`update_current_speed_towards_waypoint`). While it moves, its facing turns only
/// toward that point, straight ahead (`update_unit_heading` turns the heading toward
/// the movement waypoint, `update_current_velocity_direction_towards_waypoint`); only
/// at rest does it turn to face `face`. So a Vulture running from a Zergling that is
/// told to attack it slides about 57 px facing away, then turns, then fires.
fn stand_flingy(u: &mut Unit, face: Option<i32>) -> i32 {
    if u.speed == 0 {
        u.slide = 0;
        if let Some(dir) = face {
            turn_legs(u, dir);
        }
        return 0;
    }
    if u.slide == 0 {
        u.slide = halt_distance(u).max(1);
    }
    u.heading = turn_towards(u.heading, u.travel, u.d.facing_turn_rate());
    let accel = u.d.acceleration.max(1);
    u.speed = if halt_distance(u) >= u.slide {
        (u.speed - accel).max(0)
    } else {
        (u.speed + accel).min(u.d.top_speed_256)
    };
    u.slide
}

/// The next waypoint of unit `u` toward pixel goal `g` (planning or replanning its path
/// when the straight line is blocked) and whether it is the goal itself.
fn waypoint(
    terrain: &Terrain,
    scratch: &mut PathScratch,
    frame: u32,
    u: &mut Unit,
    g: (i32, i32),
) -> (i32, i32, bool) {
    let from = u.px();
    if u.d.flyer || terrain.segment_clear(from.0, from.1, g.0, g.1, u.need) {
        u.path.clear();
        u.path_goal = None;
        return (g.0, g.1, true);
    }
    let replan = match u.path_goal {
        None => true,
        // At most one replan per REPLAN_PERIOD frames (chasing a moving target
        // behind a wall would otherwise search every frame).
        Some(pg) => {
            u.path_i >= u.path.len()
                || (frame.wrapping_sub(u.planned_at) >= REPLAN_PERIOD
                    && (approx_distance(pg.0 - g.0, pg.1 - g.1) > REPLAN_DISTANCE
                        || u.stuck >= STUCK_FRAMES))
        }
    };
    if replan {
        let need = u.need;
        let mut path = std::mem::take(&mut u.path);
        plan(terrain, scratch, from, g, need, &mut path);
        u.path = path;
        u.path_i = 0;
        u.path_goal = Some(g);
        u.planned_at = frame;
        u.stuck = 0;
    }
    // Advance past waypoints reached (within 6 px) or already in sight of the next.
    while u.path_i + 1 < u.path.len() {
        let (wx, wy) = u.path[u.path_i];
        let near = approx_distance(wx - from.0, wy - from.1) <= 6;
        let (nx, ny) = u.path[u.path_i + 1];
        if near || terrain.segment_clear(from.0, from.1, nx, ny, u.need) {
            u.path_i += 1;
        } else {
            break;
        }
    }
    match u.path.get(u.path_i) {
        Some(&(wx, wy)) if u.path_i + 1 < u.path.len() => (wx, wy, false),
        // The last waypoint may be the reachable point nearest an unreachable goal.
        Some(&(wx, wy)) => (wx, wy, true),
        None => (g.0, g.1, true),
    }
}

/// FNV-1a, 64 bit: a tiny hash that is the same on every platform and Rust version (the
/// standard library's is not promised to be), for [`World::fingerprint`].
struct Fnv64(u64);

impl Fnv64 {
    fn new() -> Self {
        Fnv64(0xcbf2_9ce4_8422_2325)
    }
    fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn i32(&mut self, v: i32) {
        self.u64(v as u32 as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}
