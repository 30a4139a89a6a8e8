//! Replay mode: the recorded players' actions read from unit orders.

use qsrmicro::game::Command;
use qsrmicro_bridge::convert::orders;
use qsrmicro_bridge::replay::ActionTracker;
use qsrmicro_bridge::source::RawUnit;

fn unit(id: u32, player: i32, order: i32) -> RawUnit {
    RawUnit {
        id,
        bwapi_type: 66, // Protoss_Dragoon
        player,
        x: 100,
        y: 100,
        vx: 0.0,
        vy: 0.0,
        angle: 0.0,
        hp: 100,
        shields: 80,
        ground_cooldown: 0,
        attack_frame: false,
        order,
        order_target: None,
        order_target_position: None,
        target: None,
        target_position: None,
        completed: true,
    }
}

#[test]
fn order_changes_become_actions_once() {
    let mut t = ActionTracker::new();
    let idle = unit(1, 0, orders::PLAYER_GUARD);
    assert!(
        t.actions(std::slice::from_ref(&idle)).is_empty(),
        "standing is no action"
    );

    let mut moving = unit(1, 0, orders::MOVE);
    moving.order_target_position = Some((300, 400));
    let a = t.actions(std::slice::from_ref(&moving));
    assert_eq!(
        a[&0],
        vec![Command::Move {
            unit: 1,
            x: 300,
            y: 400
        }]
    );
    assert!(
        t.actions(std::slice::from_ref(&moving)).is_empty(),
        "the same order next frame is no new action"
    );

    moving.order_target_position = Some((310, 400));
    assert_eq!(
        t.actions(std::slice::from_ref(&moving))[&0],
        vec![Command::Move {
            unit: 1,
            x: 310,
            y: 400
        }],
        "a new click point is a new action"
    );

    let mut attacking = unit(1, 0, orders::ATTACK_UNIT);
    attacking.order_target = Some(7);
    let mut enemy_am = unit(7, 1, orders::ATTACK_MOVE);
    enemy_am.order_target_position = Some((5, 6));
    let a = t.actions(&[attacking.clone(), enemy_am.clone()]);
    assert_eq!(a[&0], vec![Command::Attack { unit: 1, target: 7 }]);
    assert_eq!(
        a[&1],
        vec![Command::AttackMove {
            unit: 7,
            x: 5,
            y: 6
        }],
        "each player's own"
    );

    let hold = unit(1, 0, orders::HOLD_POSITION);
    assert_eq!(
        t.actions(&[hold, enemy_am.clone()])[&0],
        vec![Command::Hold { unit: 1 }],
        "BWAPI HoldPosition is a hold"
    );
    let mut patrol = unit(1, 0, orders::PATROL);
    patrol.order_target_position = Some((40, 50));
    assert_eq!(
        t.actions(&[patrol, enemy_am.clone()])[&0],
        vec![Command::Patrol {
            unit: 1,
            x: 40,
            y: 50
        }],
        "BWAPI Patrol is a patrol to its point"
    );

    let stop = unit(1, 0, orders::STOP);
    assert_eq!(
        t.actions(&[stop, enemy_am])[&0],
        vec![Command::Stop { unit: 1 }]
    );
}

#[test]
fn save_map_paths_name_each_map_of_a_folder_of_replays() {
    use qsrmicro_bridge::relay::map_path;
    use std::path::Path;
    assert_eq!(
        map_path(Path::new("maps/{map}.json"), "(2)Fighting Spirit"),
        Path::new("maps/_2_Fighting_Spirit.json")
    );
    assert_eq!(
        map_path(Path::new("maps/real.json"), "Benzene1.1"),
        Path::new("maps/real.json")
    );
}

#[test]
fn an_attacked_unit_moving_is_no_new_attack() {
    let mut t = ActionTracker::new();
    let mut a = unit(1, 0, orders::ATTACK_UNIT);
    a.order_target = Some(7);
    a.order_target_position = Some((200, 200));
    assert_eq!(
        t.actions(std::slice::from_ref(&a))[&0],
        vec![Command::Attack { unit: 1, target: 7 }]
    );
    // BWAPI's order target position follows the target.
    a.order_target_position = Some((230, 210));
    assert!(t.actions(std::slice::from_ref(&a)).is_empty());
    a.order_target = Some(8);
    assert_eq!(
        t.actions(std::slice::from_ref(&a))[&0],
        vec![Command::Attack { unit: 1, target: 8 }],
        "a new target is a new attack"
    );
}
