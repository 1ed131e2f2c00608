//! The round trip to `kinecorr serve` from a Rust Zenoh client (the same querier, key and
//! messages as the Python client, without the Python binding): a request answered with no work
//! (undecodable bytes) and a one-env step. bench.py prints it beside the Python client's, which
//! splits the per-request overhead into the binding's share and the rest.
//!
//! Usage: bench-transport ENDPOINT [REQUESTS]; prints JSON medians in microseconds. Zenoh runs
//! on Kinecorr's runtime (`net::LOW_LATENCY_RUNTIME`) unless `ZENOH_RUNTIME` says otherwise.

use std::time::{Duration, Instant};

use kinecorr_protocol::{Open, Reply, Request, Step, keys};
use zenoh::Wait;

fn median_us(mut f: impl FnMut(), n: usize) -> f64 {
    let mut t: Vec<f64> = (0..n)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[n / 2]
}

fn main() {
    kinecorr_serve::net::use_low_latency_runtime();
    let args: Vec<String> = std::env::args().collect();
    let endpoint = args
        .get(1)
        .expect("usage: bench-transport ENDPOINT [REQUESTS]");
    let n: usize = args.get(2).map_or(2000, |a| a.parse().expect("REQUESTS"));
    let config = kinecorr_serve::net::config(
        "client",
        &[],
        std::slice::from_ref(endpoint),
        false,
        None,
        None,
    )
    .expect("config");
    let session = zenoh::open(config).wait().expect("a server at ENDPOINT");
    let ask = |key: &str, payload: Vec<u8>| -> Vec<u8> {
        let replies = session
            .get(key)
            .payload(payload)
            .timeout(Duration::from_secs(30))
            .wait()
            .expect("get");
        let reply = replies.recv().expect("a reply");
        reply
            .result()
            .expect("ok")
            .payload()
            .to_bytes()
            .into_owned()
    };
    let open = Request::Open(Open {
        protocol_version: kinecorr_protocol::PROTOCOL_VERSION,
        client: 77,
        num_envs: 1,
        seed: 0,
        task_overrides: String::new(),
    });
    let Reply::Opened(o) = kinecorr_protocol::decode(&ask(
        &keys::open("kinecorr"),
        kinecorr_protocol::encode(&open),
    ))
    .expect("reply") else {
        panic!("open failed")
    };
    let querier = session
        .declare_querier(keys::session("kinecorr"))
        .timeout(Duration::from_secs(30))
        .wait()
        .expect("querier");
    let round = |payload: Vec<u8>| {
        let replies = querier.get().payload(payload).wait().expect("get");
        let reply = replies.recv().expect("a reply");
        std::hint::black_box(reply.result().expect("ok").payload().to_bytes().len());
    };
    let step = kinecorr_protocol::encode(&Request::Step(Step {
        session: o.session,
        client: 77,
        actions: vec![0.0; o.action_size as usize],
    }));
    for _ in 0..50 {
        round(step.clone());
    }
    let bare = median_us(|| round(vec![0xff; 4]), n);
    let one = median_us(|| round(step.clone()), n);
    println!(
        "{}",
        serde_json::json!({"bare_round_trip_us": bare, "one_env_step_us": one})
    );
}
