//! The follower's cycles at the control rate on a Zenoh session: leader states in on the
//! leader key, follower states out on the follower key.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use kinecorr_protocol::teleop::{follower_key, leader_key};
use zenoh::Wait;

use crate::Teleop;

/// Runs `teleop` as teleoperation `name` on `session` until `stop` is set or `duration`
/// seconds have passed; each cycle reads every leader message waiting, runs, publishes and
/// sleeps to the next period.
pub fn run(
    session: &zenoh::Session,
    name: &str,
    teleop: &mut Teleop,
    stop: &AtomicBool,
    duration: Option<f64>,
) -> crate::Result<()> {
    let subscriber = session.declare_subscriber(leader_key(name)).wait()?;
    let publisher = session.declare_publisher(follower_key(name)).wait()?;
    let start = Instant::now();
    let period = teleop.period();
    while !stop.load(Ordering::SeqCst) && duration.is_none_or(|d| start.elapsed().as_secs_f64() < d)
    {
        let t0 = Instant::now();
        while let Ok(Some(sample)) = subscriber.try_recv() {
            teleop.receive(&sample.payload().to_bytes());
        }
        let out = teleop.cycle(t0)?;
        publisher.put(kinecorr_protocol::encode(&out)).wait()?;
        teleop.after_cycle(t0.elapsed(), out.d_c);
        let next = start + period * (teleop.cycles() as u32);
        if let Some(wait) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    drop(subscriber);
    Ok(())
}
