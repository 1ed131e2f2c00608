//! Golden byte vectors: every message's encoding is pinned in tests/golden/protocol.json, which
//! the Python suite checks too. Set KINECORR_WRITE_GOLDEN=1 to rewrite the file after a
//! deliberate protocol change (and bump PROTOCOL_VERSION).

use kinecorr_protocol::*;

fn messages() -> Vec<(&'static str, Vec<u8>)> {
    vec![
        (
            "open",
            encode(&Request::Open(Open {
                protocol_version: PROTOCOL_VERSION,
                client: 0x0102030405060708,
                num_envs: 2,
                seed: 42,
                task_overrides: "a".into(),
            })),
        ),
        (
            "step",
            encode(&Request::Step(Step {
                session: 7,
                client: 9,
                actions: vec![1.0, -0.5],
            })),
        ),
        (
            "reset",
            encode(&Request::Reset(Reset {
                session: 7,
                client: 9,
                envs: vec![0, 3],
            })),
        ),
        (
            "close",
            encode(&Request::Close(Close {
                session: 7,
                client: 9,
            })),
        ),
        (
            "inspect",
            encode(&Request::Inspect(Inspect {
                session: 7,
                client: 9,
                envs: vec![1],
            })),
        ),
        (
            "opened",
            encode(&Reply::Opened(Opened {
                session: 7,
                num_envs: 1,
                observation_size: 2,
                action_size: 1,
                episode_steps: 1000,
                control_dt: 0.02,
                terms: vec!["correspondence".into()],
                clips: vec!["walk".into(), "run".into()],
                lease_s: 30.0,
                observation: vec![0.25, 2.0],
            })),
        ),
        (
            "stepped",
            encode(&Reply::Stepped(Stepped {
                observation: vec![1.0],
                reward: vec![0.5],
                terms: vec![0.5],
                terminated: vec![1],
                truncated: vec![0],
                termination: vec![2],
                phase: vec![0.25],
                clip: vec![1],
                final_envs: vec![0],
                final_observation: vec![-1.0],
            })),
        ),
        (
            "observations",
            encode(&Reply::Observations(Observations {
                observation: vec![3.0],
            })),
        ),
        ("closed", encode(&Reply::Closed)),
        (
            "inspected",
            encode(&Reply::Inspected(Inspected {
                envs: vec![1],
                steps: vec![3],
                frame: vec![5],
                base: vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                q: vec![0.5],
                d_c: vec![2.5],
                reference_base: vec![0.25, 0.0, 1.0],
                robot_nodes: vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.5],
                reference_nodes: vec![0.0, 0.0, 0.75],
                robot_edges: vec![0, 1],
                reference_edges: vec![],
                pairs: vec![0, 1],
                clip: vec![1],
                base_velocity: vec![0.5, 0.0, 0.0, 0.0, 0.0, -0.25],
                qd: vec![1.5],
            })),
        ),
        (
            "evaluate",
            encode(&Request::Evaluate(Evaluate {
                session: 7,
                client: 9,
                envs: vec![1],
                clip: vec![0],
                frame: vec![12],
                base: vec![0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
                base_velocity: vec![0.5, 0.0, 0.0, 0.0, 0.0, 0.25],
                q: vec![-0.5],
                qd: vec![2.0],
                action: vec![0.25],
                previous_action: vec![-1.0],
            })),
        ),
        (
            "evaluated",
            encode(&Reply::Evaluated(Evaluated {
                observation: vec![1.0, 2.0],
                reward: vec![0.75],
                terms: vec![0.75],
                termination: vec![1],
                phase: vec![0.5],
                offset: vec![-0.25],
                d_c: vec![0.125],
                joint_error: vec![0.0625],
                reference_base: vec![1.0, 0.0, 0.75],
                robot_nodes: vec![0.0, 0.0, 1.0],
                reference_nodes: vec![0.5, 0.0, 1.0],
            })),
        ),
        (
            "error",
            encode(&Reply::Error(ErrorReply {
                code: codes::UNKNOWN_SESSION,
                fatal: true,
                message: "gone".into(),
            })),
        ),
    ]
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

#[test]
fn encodings_match_the_golden_file() {
    let path =
        std::path::Path::new(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
            .join("../../tests/golden/protocol.json");
    let ours: Vec<(&str, String)> = messages().into_iter().map(|(n, b)| (n, hex(&b))).collect();
    if std::env::var_os("KINECORR_WRITE_GOLDEN").is_some() {
        let body: Vec<String> = ours
            .iter()
            .map(|(n, h)| format!("  \"{n}\": \"{h}\""))
            .collect();
        std::fs::write(&path, format!("{{\n{}\n}}\n", body.join(",\n"))).unwrap();
        // A rewritten file would match by construction: never pass on it.
        panic!(
            "rewrote {}: review the diff, then rerun without KINECORR_WRITE_GOLDEN",
            path.display()
        );
    }
    let text = std::fs::read_to_string(&path).expect("tests/golden/protocol.json");
    for (name, h) in &ours {
        let line = format!("\"{name}\": \"{h}\"");
        assert!(
            text.contains(&line),
            "{name}: encoding {h} is not the golden one"
        );
    }
    // The layout by hand for one message: Step = tag 1 (u32), session 7 (u64), client 9 (u64),
    // 2 actions (u64 length) then two little-endian f32.
    let step = &messages()[1].1;
    let mut expected = vec![1, 0, 0, 0];
    expected.extend(7u64.to_le_bytes());
    expected.extend(9u64.to_le_bytes());
    expected.extend(2u64.to_le_bytes());
    expected.extend(1.0f32.to_le_bytes());
    expected.extend((-0.5f32).to_le_bytes());
    assert_eq!(step, &expected);
}

#[test]
fn messages_round_trip_and_garbage_is_an_error() {
    let r = Request::Step(Step {
        session: 1,
        client: 2,
        actions: vec![0.5; 3],
    });
    assert_eq!(decode::<Request>(&encode(&r)).unwrap(), r);
    assert!(decode::<Request>(&[9, 0, 0, 0]).is_err(), "unknown variant");
    let mut long = encode(&r);
    long.push(0);
    assert!(
        decode::<Request>(&long)
            .unwrap_err()
            .message
            .contains("trailing")
    );
    assert!(decode::<Request>(&encode(&r)[..10]).is_err(), "truncated");
}

#[test]
fn only_an_open_is_recognised_as_one_without_decoding() {
    let requests: Vec<_> = messages()
        .into_iter()
        .filter_map(|(name, bytes)| decode::<Request>(&bytes).ok().map(|r| (name, r, bytes)))
        .collect();
    assert!(
        requests.len() >= 5,
        "every request kind is in the golden set"
    );
    for (name, request, bytes) in requests {
        assert_eq!(
            Request::is_open(&bytes),
            matches!(request, Request::Open(_)),
            "{name}"
        );
    }
    assert!(!Request::is_open(&[0, 0, 0]) && !Request::is_open(&[]));
}
