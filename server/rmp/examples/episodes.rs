//! Plays every scripted motion through the RMP follower and the IK baseline and prints the
//! summaries (a development aid; `kinecorr teleop --bench` is the benchmark).
use kinecorr_correspondence::KinematicModel;
use kinecorr_rmp::episode::{Meter, run_follower, run_ik};
use kinecorr_rmp::scripted::{Motion, trajectory};
use kinecorr_rmp::{Follower, TeleopConfig};

fn main() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let args: Vec<String> = std::env::args().collect();
    let cfg = match args.get(1) {
        Some(p) => TeleopConfig::from_file(p).unwrap(),
        None => TeleopConfig::default(),
    };
    let leader = KinematicModel::from_urdf_file(root.join("configs/robots/panda.urdf")).unwrap();
    let fpath = root.join("configs/robots/ur10e.urdf");
    let follower = KinematicModel::from_urdf_file(&fpath).unwrap();
    let urdf = urdf_rs::read_file(&fpath).unwrap();
    for motion in Motion::ALL {
        let mut f = Follower::new(leader.clone(), follower.clone(), &urdf, &cfg).unwrap();
        let traj = trajectory(
            &leader,
            &f.calibration.leader_home,
            "panda_hand",
            motion,
            cfg.control.rate_hz,
        )
        .unwrap();
        let mut meter = Meter::new(&f, &cfg.obstacle, cfg.rmp.self_collision.skip_neighbours);
        let t0 = std::time::Instant::now();
        let tr = run_follower(&mut f, &traj, &mut meter);
        let el = t0.elapsed().as_secs_f64() / traj.len() as f64;
        println!(
            "{:10} rmp {:?} ({:.1} us/step incl. metering, {} nodes)",
            motion.name(),
            tr.summary(),
            el * 1e6,
            f.flow().nodes().len()
        );
        let mut f = Follower::new(leader.clone(), follower.clone(), &urdf, &cfg).unwrap();
        let mut meter = Meter::new(&f, &cfg.obstacle, cfg.rmp.self_collision.skip_neighbours);
        let tr = run_ik(&mut f, &traj, &mut meter);
        println!("{:10} ik  {:?}", motion.name(), tr.summary());
    }
}
