//! Weapon arithmetic: the damage of one hit in BW's 1/256 fixed point, the weapon
//! cooldown with the engine's random jitter, and how long a bullet takes to land.

use crate::game::{DamageType, UnitSize};
use rand::RngExt;

/// Half a hit point in 1/256: the least damage a hit does.
pub const MIN_DAMAGE_256: i32 = 128;

/// The outcome of one hit on one target, 1/256 hit points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HitOutcome {
    /// Shields removed.
    pub shield_damage: i32,
    /// Hit points removed.
    pub hp_damage: i32,
}

/// One hit of `damage_256` (base + bonus × upgrades, 1/256 hp) of type `damage_type` on a
/// target of `size` with `armor` (hp) and `shields_256` shields left (1/256), in the order
/// of bw_units.md: floor 0.5; shields absorb first without size modifier; the rest loses
/// armour (floor 0) and takes the size multiplier; without shield damage at least 0.5.
/// Shield armour (Plasma Shields) is 0: the emulator has no upgrades.
pub fn hit_damage(
    damage_256: i32,
    damage_type: DamageType,
    size: UnitSize,
    armor: i32,
    shields_256: i32,
) -> HitOutcome {
    let mut damage = damage_256.max(MIN_DAMAGE_256);
    let mut shield_damage = 0;
    if shields_256 >= 256 {
        shield_damage = damage.min(shields_256);
        damage -= shield_damage;
    }
    let mut hp_damage = 0;
    if damage > 0 || shield_damage == 0 {
        let after_armor = (damage - armor * 256).max(0);
        hp_damage = after_armor * damage_type.size_multiplier_256(size) / 256;
        if shield_damage == 0 && hp_damage < MIN_DAMAGE_256 {
            hp_damage = MIN_DAMAGE_256;
        }
    }
    HitOutcome {
        shield_damage,
        hp_damage,
    }
}

/// The cooldown after a shot, frames: the weapon's table value plus a random −1..+2,
/// clamped to 5..250 (BW's `getWeaponCooldown` jitter; no Stim/Ensnare in the emulator).
pub fn jittered_cooldown<R: rand::Rng + ?Sized>(base: i32, rng: &mut R) -> i32 {
    (base + rng.random_range(-1..=2)).clamp(5, 250)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::UnitType;
    use rand::SeedableRng;

    /// Applies hits of `attacker`'s weapon to a fresh `target` until it dies; hit count.
    fn hits_to_kill(attacker: UnitType, target: UnitType) -> (u32, Vec<HitOutcome>) {
        let w = attacker.data().weapon.unwrap();
        let t = target.data();
        let (mut hp, mut sh) = (t.hp * 256, t.shields * 256);
        let mut n = 0;
        let mut log = Vec::new();
        while hp > 0 {
            let o = hit_damage(w.damage * 256, w.damage_type, t.size, t.armor, sh);
            sh -= o.shield_damage;
            hp -= o.hp_damage;
            log.push(o);
            n += 1;
            assert!(n < 10_000);
        }
        (n, log)
    }

    #[test]
    fn dragoon_takes_twenty_hydralisk_hits() {
        let (n, log) = hits_to_kill(UnitType::ZergHydralisk, UnitType::ProtossDragoon);
        // 80 shields / 10 = 8 hits on shields, then (10 − 1) × 100 % = 9 per hit on 100 hp.
        assert!(
            log[..8]
                .iter()
                .all(|o| o.shield_damage == 2560 && o.hp_damage == 0)
        );
        assert!(
            log[8..]
                .iter()
                .all(|o| o.shield_damage == 0 && o.hp_damage == 9 * 256)
        );
        assert_eq!(n, 20);
    }

    #[test]
    fn concussive_against_large_and_shields_without_size() {
        // Vulture grenade (20 concussive) on a Dragoon: 20 per hit on shields (no size
        // modifier), then (20 − 1) × 25 % = 4.75 per hit on hp.
        let t = UnitType::ProtossDragoon.data();
        let o = hit_damage(20 * 256, DamageType::Concussive, t.size, t.armor, 80 * 256);
        assert_eq!(
            o,
            HitOutcome {
                shield_damage: 20 * 256,
                hp_damage: 0
            }
        );
        let o = hit_damage(20 * 256, DamageType::Concussive, t.size, t.armor, 0);
        assert_eq!(o.hp_damage, 19 * 64);
        // Concussive on Medium (Hydralisk): 50 %.
        let o = hit_damage(20 * 256, DamageType::Concussive, UnitSize::Medium, 0, 0);
        assert_eq!(o.hp_damage, 10 * 256);
        // Shields that run out mid-hit pass the rest on to armour and size.
        let o = hit_damage(20 * 256, DamageType::Concussive, t.size, 1, 5 * 256);
        assert_eq!(
            o,
            HitOutcome {
                shield_damage: 5 * 256,
                hp_damage: 14 * 64
            }
        );
    }

    #[test]
    fn every_hit_does_at_least_half_a_point() {
        let o = hit_damage(5 * 256, DamageType::Normal, UnitSize::Large, 10, 0);
        assert_eq!(o.hp_damage, 128);
        let o = hit_damage(5 * 256, DamageType::Concussive, UnitSize::Large, 4, 0);
        assert_eq!(o.hp_damage, 128);
        // Less than a shield point left: shields do not absorb.
        let o = hit_damage(6 * 256, DamageType::Normal, UnitSize::Small, 0, 200);
        assert_eq!(
            o,
            HitOutcome {
                shield_damage: 0,
                hp_damage: 6 * 256
            }
        );
    }

    #[test]
    fn zealot_hits_twice_per_attack() {
        // Two Psi Blades hits of 8 per attack: a Zergling (35 hp) dies on the third attack.
        let t = UnitType::ZergZergling.data();
        let z = UnitType::ProtossZealot.data();
        let w = z.weapon.unwrap();
        let mut hp = t.hp * 256;
        let mut attacks = 0;
        while hp > 0 {
            for _ in 0..z.hits {
                hp -= hit_damage(w.damage * 256, w.damage_type, t.size, t.armor, 0).hp_damage;
            }
            attacks += 1;
        }
        assert_eq!(z.hits, 2);
        assert_eq!(attacks, 3);
    }

    #[test]
    fn cooldown_jitter_stays_within_bounds() {
        let mut rng = rand_pcg::Pcg32::seed_from_u64(7);
        let mut seen = [false; 4];
        for _ in 0..2000 {
            let c = jittered_cooldown(30, &mut rng);
            assert!((29..=32).contains(&c), "{c}");
            seen[(c - 29) as usize] = true;
            assert!((5..=250).contains(&jittered_cooldown(4, &mut rng)));
            assert_eq!(jittered_cooldown(400, &mut rng), 250);
        }
        assert!(seen.iter().all(|&s| s), "all of −1..+2 occur");
    }
}

/// How a weapon's bullet reaches its target (weapons.dat behaviour and the flingy.dat
/// motion of its graphic, 1.16.1 data as OpenBW loads it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bullet {
    /// Damage on the frame of the attack (appear on target: Gauss Rifle, Needle Spines,
    /// melee blades and claws; also every weapon whose figures are not known here).
    Instant,
    /// Damage a fixed number of frames after the attack, with no miss roll (appear on
    /// attacker: the Flame Thrower's iscript waits 5 frames before `domissiledmg`).
    Delayed(u32),
    /// A projectile that starts at rest `launch` px in front of the shooter's centre and
    /// gains `accel_256` (1/256 px per frame, each frame) up to `top_256`, never braking;
    /// damage on the frame it arrives (OpenBW `bullet_state_move` / `bullet_state_follow`).
    Flying {
        accel_256: i32,
        top_256: i32,
        launch: i32,
    },
}

impl Bullet {
    /// The bullet of the weapon named `weapon` (BWAPI name): Fragmentation Grenade flingy
    /// 145 (top 8533, acceleration 667, launched 20 px ahead), Phase Disruptor flingy 159
    /// (top 17067, acceleration 850), Flame Thrower 5 frames; the rest at once.
    pub fn of(weapon: &str) -> Bullet {
        match weapon {
            "Fragmentation_Grenade" => Bullet::Flying {
                accel_256: 667,
                top_256: 8533,
                launch: 20,
            },
            "Phase_Disruptor" => Bullet::Flying {
                accel_256: 850,
                top_256: 17067,
                launch: 0,
            },
            "Flame_Thrower" => Bullet::Delayed(5),
            _ => Bullet::Instant,
        }
    }

    /// Frames from the attack to the damage for a target `distance` px from the shooter's
    /// centre: a flying bullet moves min(k × accel, top) on its k-th step, the first on the
    /// frame it is made, and lands on the step whose speed covers what is left (OpenBW
    /// `set_movement_values` snaps it onto the target). Dragoon: 32 px → 3 frames, 160 → 9.
    pub fn flight_frames(self, distance: i32) -> u32 {
        match self {
            Bullet::Instant => 0,
            Bullet::Delayed(n) => n,
            Bullet::Flying {
                accel_256,
                top_256,
                launch,
            } => {
                let mut left = i64::from((distance - launch).max(0)) * 256;
                let mut k = 1i64;
                loop {
                    let speed = (k * i64::from(accel_256)).min(i64::from(top_256));
                    if speed >= left {
                        return (k - 1) as u32;
                    }
                    left -= speed;
                    k += 1;
                }
            }
        }
    }

    /// Whether the shot rolls for a miss when it is made (1 in 256 on open ground; OpenBW
    /// `initialize_bullet`, `unit_target_miss_chance`); the Flame Thrower does not.
    pub fn can_miss(self) -> bool {
        !matches!(self, Bullet::Delayed(_))
    }
}

#[cfg(test)]
mod bullet_tests {
    use super::Bullet;

    #[test]
    fn flight_times_follow_the_flingy_motion() {
        // From the flingy figures by hand (arrival on the step whose speed covers the rest).
        let dragoon = Bullet::of("Phase_Disruptor");
        let got: Vec<u32> = [32, 64, 96, 128, 160, 192, 224]
            .iter()
            .map(|&d| dragoon.flight_frames(d))
            .collect();
        assert_eq!(got, [3, 5, 7, 8, 9, 10, 11]);
        let vulture = Bullet::of("Fragmentation_Grenade");
        let got: Vec<u32> = [32, 64, 96, 128, 160, 192, 224]
            .iter()
            .map(|&d| vulture.flight_frames(d + 20))
            .collect();
        assert_eq!(got, [4, 6, 8, 9, 10, 11, 12]);
        assert_eq!(Bullet::of("Flame_Thrower").flight_frames(30), 5);
        assert_eq!(Bullet::of("Gauss_Rifle").flight_frames(128), 0);
        assert!(!Bullet::of("Flame_Thrower").can_miss());
    }
}
