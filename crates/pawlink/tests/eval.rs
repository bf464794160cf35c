//! `pawlink eval`'s episodes: a traced episode is the very episode the evaluation ran under its
//! number, so an episode the report names as fallen can be replayed and plotted alone.

use std::sync::Arc;

use pawlink::eval::{EvalConfig, TracePoint, evaluate, trace};
use pawlink_robot::{Gesture, GestureLibrary, Leg};

mod common;

const FL: usize = Leg::FrontLeft as usize;

/// When the traced paw first carried under 5 N and first rose 3 cm, s after the command.
fn lift_times(points: &[TracePoint]) -> (Option<f64>, Option<f64>) {
    let first = |f: &dyn Fn(&TracePoint) -> bool| points.iter().find(|p| f(p)).map(|p| p.t);
    (
        first(&|p| p.foot_force[FL] < pawlink::eval::LIFTED_FORCE),
        first(&|p| p.paw_height > pawlink::eval::RAISED_HEIGHT),
    )
}

#[test]
fn a_traced_episode_is_the_one_the_evaluation_ran_under_that_number() {
    let library: Arc<dyn GestureLibrary> = Arc::new(common::shipped_library());
    let config = EvalConfig {
        gesture: Gesture::G1,
        episodes: 4,
        seconds: 2.0,
        seed: 3,
        target_height: 0.27,
        randomise_physics: false,
        perturb: pawlink::perturb::Factors::ALL,
        control_period: 0.02,
        lifted_leg: FL,
        measures_target: false,
        rest_policy: None,
    };
    let (report, episodes) = evaluate(library.clone(), &config).expect("the evaluation runs");
    assert_eq!(report.fallen_episodes.len(), report.falls);
    let evaluated: Vec<_> = episodes.iter().map(|e| (e.first_lift, e.first_raise)).collect();
    assert!(evaluated.iter().any(|x| *x != evaluated[0]), "the episodes differ: {evaluated:?}");
    for (k, expected) in evaluated.iter().enumerate() {
        let points = trace(library.clone(), &config, k).expect("the episode replays");
        assert_eq!(lift_times(&points), *expected, "episode {k}");
    }
}
