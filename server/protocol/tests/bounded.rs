//! The bounded decoder against bincode's own on every message kind, and on bytes no encoder
//! wrote: lengths past the end, lengths past the limit, bad tags, bad bools, bad UTF-8.

use kinecorr_protocol::*;

fn golden() -> Vec<(String, Vec<u8>)> {
    let path =
        std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
            .join("../../tests/golden/protocol.json");
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter_map(|l| {
            let (name, hex) = l.trim().trim_end_matches(',').split_once(": ")?;
            let hex = hex.trim_matches('"');
            let bytes = (0..hex.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
                .collect();
            Some((name.trim_matches('"').to_string(), bytes))
        })
        .collect()
}

/// bincode's own decoder, with a (compile-time) limit so that bytes it was not meant for cannot
/// make it allocate much.
fn bincode_decode<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Option<T> {
    let config = bincode::config::legacy().with_limit::<4096>();
    match bincode::serde::decode_from_slice::<T, _>(bytes, config) {
        Ok((v, used)) if used == bytes.len() => Some(v),
        _ => None,
    }
}

#[test]
fn golden_messages_decode_as_bincode_decodes_them() {
    let all = golden();
    assert_eq!(all.len(), 13);
    for (name, bytes) in &all {
        let ours_req = decode::<Request>(bytes).ok();
        let ours_rep = decode::<Reply>(bytes).ok();
        assert_eq!(
            ours_req,
            bincode_decode::<Request>(bytes),
            "{name} as a request"
        );
        assert_eq!(
            ours_rep,
            bincode_decode::<Reply>(bytes),
            "{name} as a reply"
        );
        assert!(ours_req.is_some() || ours_rep.is_some(), "{name} decodes");
    }
}

/// Small seeded generator (the test needs no statistics, only many different messages).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 11
    }
    fn f32s(&mut self, n: usize) -> Vec<f32> {
        (0..n)
            .map(|_| f32::from_bits(self.next() as u32))
            .filter(|v| !v.is_nan())
            .collect()
    }
    fn f64s(&mut self, n: usize) -> Vec<f64> {
        (0..n)
            .map(|_| f64::from_bits(self.next() << 11 | self.next() >> 42))
            .filter(|v| !v.is_nan())
            .collect()
    }
    fn u32s(&mut self, n: usize) -> Vec<u32> {
        (0..n).map(|_| self.next() as u32).collect()
    }
}

#[test]
fn random_messages_round_trip_through_both_decoders() {
    let mut g = Lcg(7);
    for k in 0..2000 {
        let n = (g.next() % 40) as usize;
        let text: String = (0..n)
            .map(|_| char::from_u32((g.next() % 0x3000) as u32).unwrap_or('x'))
            .collect();
        let request = match k % 6 {
            0 => Request::Open(Open {
                protocol_version: g.next() as u32,
                client: g.next(),
                num_envs: g.next() as u32,
                seed: g.next(),
                task_overrides: text.clone(),
            }),
            1 => Request::Step(Step {
                session: g.next(),
                client: g.next(),
                actions: g.f32s(n),
            }),
            2 => Request::Reset(Reset {
                session: g.next(),
                client: g.next(),
                envs: g.u32s(n),
            }),
            3 => Request::Close(Close {
                session: g.next(),
                client: g.next(),
            }),
            4 => Request::Inspect(Inspect {
                session: g.next(),
                client: g.next(),
                envs: g.u32s(n),
            }),
            _ => Request::Evaluate(Evaluate {
                session: g.next(),
                client: g.next(),
                envs: g.u32s(n % 3),
                clip: g.u32s(n % 2),
                frame: g.u32s(n % 4),
                base: g.f64s(n),
                base_velocity: g.f64s(n / 2),
                q: g.f64s(n),
                qd: g.f64s(n % 5),
                action: g.f32s(n),
                previous_action: g.f32s(n / 3),
            }),
        };
        let bytes = encode(&request);
        assert_eq!(decode::<Request>(&bytes).unwrap(), request);
        let reply = match k % 3 {
            0 => Reply::Opened(Opened {
                session: g.next(),
                num_envs: 1,
                observation_size: 2,
                action_size: 3,
                episode_steps: 4,
                control_dt: 0.02,
                terms: vec![text.clone(); n % 4],
                clips: vec![text.clone(); n % 3],
                lease_s: 1.5,
                observation: g.f32s(n),
            }),
            1 => Reply::Stepped(Stepped {
                observation: g.f32s(n),
                reward: g.f32s(n / 2),
                terms: g.f32s(n),
                terminated: vec![1; n % 3],
                truncated: vec![0; n % 2],
                termination: vec![1; n % 5],
                phase: g.f32s(n % 3),
                clip: vec![2; n % 4],
                final_envs: vec![0; n % 3],
                final_observation: g.f32s(n),
            }),
            _ => Reply::Error(ErrorReply {
                code: g.next() as u32,
                fatal: k % 2 == 0,
                message: text,
            }),
        };
        let bytes = encode(&reply);
        assert_eq!(decode::<Reply>(&bytes).unwrap(), reply);
        assert_eq!(bincode_decode::<Reply>(&bytes).unwrap(), reply);
    }
}

#[test]
fn every_truncation_and_byte_change_decodes_as_a_limited_bincode_does() {
    for (name, message) in golden() {
        for end in 0..message.len() {
            let cut = &message[..end];
            if decode::<Request>(&message).is_ok() {
                assert!(decode::<Request>(cut).is_err(), "{name}[..{end}]");
            } else {
                assert!(decode::<Reply>(cut).is_err(), "{name}[..{end}]");
            }
        }
        for at in 0..message.len() {
            for b in 0..=255u8 {
                let mut m = message.clone();
                m[at] = b;
                let ours = decode_bounded::<Request>(&m, 4096).ok();
                let theirs = bincode_decode::<Request>(&m);
                assert_eq!(ours, theirs, "{name}[{at}] = {b}");
            }
        }
    }
}

#[test]
fn errors_name_the_field_and_what_was_expected() {
    let open = encode(&Request::Open(Open {
        protocol_version: 2,
        client: 1,
        num_envs: 2,
        seed: 3,
        task_overrides: "ab".into(),
    }));
    // The repro of the report: a task_overrides length of about 1.3e14.
    let mut huge = open.clone();
    huge[28..36].copy_from_slice(&0x7400_00d9_0003u64.to_le_bytes());
    let e = decode::<Request>(&huge).unwrap_err();
    assert_eq!(e.path, "Open.task_overrides");
    assert!(e.message.contains("over the message limit"), "{e}");
    let mut past_end = open.clone();
    past_end[28] = 9;
    let e = decode::<Request>(&past_end).unwrap_err();
    assert_eq!(e.path, "Open.task_overrides");
    assert!(
        e.message
            .contains("needs at least 9 bytes; the message has 2 left"),
        "{e}"
    );
    let e = decode::<Request>(&[9, 0, 0, 0]).unwrap_err();
    assert!(
        e.to_string().contains(
            "Request tag 9 at byte 0; expected 0 to 5 (Open, Step, Reset, Close, Inspect, Evaluate)"
        ),
        "{e}"
    );
    let e = decode::<Request>(&open[..18]).unwrap_err();
    assert_eq!(e.path, "Open.num_envs");
    let mut bad_utf8 = open.clone();
    bad_utf8[36] = 0xff;
    assert!(
        decode::<Request>(&bad_utf8)
            .unwrap_err()
            .message
            .contains("not UTF-8")
    );
    let mut trailing = open.clone();
    trailing.push(0);
    assert!(
        decode::<Request>(&trailing)
            .unwrap_err()
            .message
            .contains("1 trailing bytes")
    );
    let error = encode(&Reply::Error(ErrorReply {
        code: 1,
        fatal: true,
        message: String::new(),
    }));
    let mut bad_bool = error.clone();
    bad_bool[8] = 2;
    let e = decode::<Reply>(&bad_bool).unwrap_err();
    assert_eq!(e.path, "Error.fatal");
    // A step whose action count is under the limit but past the end.
    let step = encode(&Request::Step(Step {
        session: 1,
        client: 2,
        actions: vec![1.0],
    }));
    let mut long = step.clone();
    long[20..28].copy_from_slice(&1000u64.to_le_bytes());
    let e = decode_bounded::<Request>(&long, 1 << 20).unwrap_err();
    assert_eq!(e.path, "Step.actions");
    let e = decode_bounded::<Request>(&long, 100).unwrap_err();
    assert!(
        e.message.contains("over the message limit of 100 bytes"),
        "{e}"
    );
}
