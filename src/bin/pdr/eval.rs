//! `pdr eval steps|distance|attitude|headings|track|events REC...`: accuracy against the
//! recordings' ground truth, one file per evaluation.

#[derive(clap::Subcommand)]
pub enum EvalCommand {
    /// Step detection against ground-truth step instants (e.g. the Oxford data).
    Steps(crate::eval_steps::StepsArgs),
    /// Walked distance (sum of step lengths from a profile) against the true distance
    /// (e.g. the SLE walks).
    Distance(crate::eval_distance::DistanceArgs),
    /// Attitude against a reference orientation (e.g. the motion capture of the attitude
    /// data), pdr's filter and the phone's rotation vector side by side.
    Attitude(crate::eval_attitude::AttitudeArgs),
    /// Step headings (walking direction per step) against the reference trajectory's
    /// direction of motion (e.g. the motion capture of the attitude data).
    Headings(crate::eval_headings::HeadingsArgs),
    /// Trajectories against ground-truth waypoints (e.g. the ILC traces).
    Track(Box<crate::eval_track::EvalArgs>),
    /// Detected events against the true ones (e.g. simulated walks).
    Events(crate::eval_events::EvalArgs),
}

pub fn run(c: EvalCommand) -> u8 {
    let jobs = match &c {
        EvalCommand::Steps(a) => a.common.jobs,
        EvalCommand::Distance(a) => a.common.jobs,
        EvalCommand::Attitude(a) => a.jobs,
        EvalCommand::Headings(a) => a.jobs,
        EvalCommand::Track(a) => a.jobs,
        EvalCommand::Events(a) => a.jobs,
    };
    if let Some(j) = jobs {
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(j.max(1))
            .build_global();
    }
    match c {
        EvalCommand::Steps(a) => crate::eval_steps::steps(a),
        EvalCommand::Distance(a) => crate::eval_distance::dist(a),
        EvalCommand::Attitude(a) => crate::eval_attitude::run(a),
        EvalCommand::Headings(a) => crate::eval_headings::headings(a),
        EvalCommand::Track(a) => crate::eval_track::eval(*a),
        EvalCommand::Events(a) => crate::eval_events::eval(a),
    }
}
