//! `handover:PHASE:AGENT` splits a team's commands by phase without losing or doubling any.

#[test]
fn with_the_expert_on_both_sides_it_plays_the_experts_game() {
    // Every command reaches its unit: the split loses and doubles none.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("maps/kiting.json");
    let s = qsrmicro::sim::Scenario::load(&path).unwrap();
    let play = |spec: &str| {
        let mut a = qsrmicro::agents::by_name(spec).unwrap();
        let mut b = qsrmicro::agents::by_name(s.opponent()).unwrap();
        qsrmicro::run::run_episode(&s, [a.as_mut(), b.as_mut()], 5)
    };
    let expert = play("expert");
    assert!(expert.score_value > 0.0);
    // (`targets` is left out: the expert's shot memory keeps a target that its
    // priority may no longer rank first.)
    for phase in qsrmicro::agents::handover::Phase::NAMES
        .iter()
        .filter(|&&p| p != "targets")
    {
        let h = play(&format!("handover:{phase}:expert"));
        assert_eq!(
            (h.frames, h.score_value),
            (expert.frames, expert.score_value),
            "{phase}"
        );
    }
    // A weaker agent outside the phase changes the game.
    let random = play("handover:cooling:random");
    assert_ne!(
        (random.frames, random.score_value),
        (expert.frames, expert.score_value)
    );
}
