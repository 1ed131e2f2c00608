//! The service on encoded bytes, with the real task (rapier worlds, the default walk): bad
//! bytes of every kind get an error reply and leave every session as it was.

use std::path::PathBuf;

use kinecorr_protocol::{Close, ErrorReply, Open, Step, Stepped};

use super::*;

fn root() -> PathBuf {
    PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test")).join("../..")
}

fn service(max_envs_per_session: usize) -> Service {
    let r = root();
    let read = |p: &str| std::fs::read_to_string(r.join(p)).unwrap();
    let dir = PathBuf::from(
        std::env::var("KINECORR_MOTION_DIR")
            .expect("KINECORR_MOTION_DIR is not set: run scripts/test.sh"),
    );
    let clip = |name: &str| {
        let motion = kinecorr_motion::load_deepmimic(
            dir.join(format!("{name}.txt")),
            dir.join("humanoid.urdf"),
            0.25,
        )
        .expect("the DeepMimic clips (scripts/test.sh fetches them)");
        (name.to_owned(), motion)
    };
    let assets = Assets::new(
        (&read("configs/h1_imitation.toml"), "h1_imitation.toml"),
        (&read("configs/retarget.toml"), "retarget.toml"),
        (&read("configs/robots/h1.urdf"), "h1.urdf"),
        vec![clip("humanoid3d_walk"), clip("humanoid3d_run")],
    )
    .expect("the shipped configs");
    Service::new(
        assets,
        Limits {
            max_sessions: 4,
            max_envs_per_session,
            max_message_bytes: 1 << 16,
            lease: Duration::from_secs(600),
        },
    )
}

fn golden() -> Vec<(String, Vec<u8>)> {
    let text = std::fs::read_to_string(root().join("tests/golden/protocol.json")).unwrap();
    let map: std::collections::BTreeMap<String, String> = serde_json::from_str(&text).unwrap();
    map.into_iter()
        .map(|(name, hex)| {
            let bytes = (0..hex.len())
                .step_by(2)
                .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
                .collect();
            (name, bytes)
        })
        .collect()
}

fn ask(s: &mut Service, request: &Request) -> Reply {
    protocol::decode(&s.handle(&protocol::encode(request))).expect("replies decode")
}

fn open(s: &mut Service, client: u64, num_envs: u32, seed: u64) -> Opened {
    let request = Request::Open(Open {
        protocol_version: protocol::PROTOCOL_VERSION,
        client,
        num_envs,
        seed,
        task_overrides: String::new(),
    });
    match ask(s, &request) {
        Reply::Opened(o) => o,
        other => panic!("open failed: {other:?}"),
    }
}

fn step_zeros(s: &mut Service, o: &Opened, client: u64) -> Stepped {
    let actions = vec![0.0; (o.num_envs * o.action_size) as usize];
    let request = Request::Step(Step {
        session: o.session,
        client,
        actions,
    });
    match ask(s, &request) {
        Reply::Stepped(st) => st,
        other => panic!("step failed: {other:?}"),
    }
}

fn error_of(reply: &[u8]) -> ErrorReply {
    match protocol::decode::<Reply>(reply).expect("replies decode") {
        Reply::Error(e) => e,
        other => panic!("expected an error reply, got {other:?}"),
    }
}

#[test]
fn the_reported_allocation_request_is_a_malformed_reply_naming_the_field() {
    let mut s = service(8);
    let hex = "0000000002000000b97f69f7a7ef9a44020000000300d900000000000000000000740000";
    let bytes: Vec<u8> = (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
        .collect();
    let e = error_of(&s.handle(&bytes));
    assert_eq!((e.code, e.fatal), (codes::MALFORMED, false));
    assert!(
        e.message.contains("Open.task_overrides") && e.message.contains("limit"),
        "{}",
        e.message
    );
}

/// Every truncation and every single-byte change of every golden message, sent as a request:
/// each gets a reply that decodes, valid opens are closed again, and a session opened before
/// steps afterwards exactly like a fresh one.
#[test]
fn every_truncation_and_byte_change_of_the_golden_messages_gets_a_reply() {
    let mut s = service(4);
    let before = open(&mut s, 77, 2, 5);
    let (mut errors, mut valid) = (0usize, 0usize);
    let mut send = |s: &mut Service, bytes: &[u8]| match protocol::decode::<Reply>(&s.handle(bytes))
        .expect("every reply decodes")
    {
        Reply::Error(e) => {
            assert!((codes::MALFORMED..=codes::INTERNAL).contains(&e.code));
            assert_ne!(e.code, codes::INTERNAL, "{}", e.message);
            errors += 1;
        }
        Reply::Opened(o) => {
            let Ok(Request::Open(req)) = protocol::decode::<Request>(bytes) else {
                panic!("only an open request opens a session")
            };
            let close = Request::Close(Close {
                session: o.session,
                client: req.client,
            });
            assert_eq!(ask(s, &close), Reply::Closed);
            valid += 1;
        }
        _ => valid += 1,
    };
    // The golden open carries overrides that are not TOML; this one opens for real, so
    // its changed client and seed bytes open (and close) thousands of sessions.
    let opens = protocol::encode(&Request::Open(Open {
        protocol_version: protocol::PROTOCOL_VERSION,
        client: 0x0102030405060708,
        num_envs: 1,
        seed: 42,
        task_overrides: String::new(),
    }));
    let messages = golden().into_iter().map(|(_, m)| m).chain([opens]);
    for message in messages {
        for end in 0..message.len() {
            send(&mut s, &message[..end]);
        }
        for at in 0..message.len() {
            for b in 0..=255u8 {
                if b != message[at] {
                    let mut changed = message.clone();
                    changed[at] = b;
                    send(&mut s, &changed);
                }
            }
        }
    }
    assert!(
        errors > 100_000 && valid > 4_000,
        "{errors} errors, {valid} valid"
    );
    assert_eq!(
        s.sessions.len(),
        1,
        "only the session opened before is left"
    );
    let after = open(&mut s, 78, 2, 5);
    assert_eq!(after.observation, before.observation);
    assert_eq!(
        step_zeros(&mut s, &before, 77).observation,
        step_zeros(&mut s, &after, 78).observation
    );
}

/// Random bytes and random multi-byte mutations (changes, insertions, deletions, splices of
/// two messages) of the golden messages, seeded: every one gets a reply that decodes and
/// none is an internal error.
#[test]
fn random_and_mutated_bytes_get_replies() {
    let mut s = service(2);
    let golden: Vec<Vec<u8>> = golden().into_iter().map(|(_, m)| m).collect();
    let mut state = 0x9e3779b97f4a7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for k in 0..20_000 {
        let bytes: Vec<u8> = if k % 4 == 0 {
            (0..next() % 200).map(|_| next() as u8).collect()
        } else {
            let mut m = golden[next() as usize % golden.len()].clone();
            for _ in 0..1 + next() % 4 {
                let at = next() as usize % (m.len() + 1);
                match next() % 4 {
                    0 if at < m.len() => m[at] = next() as u8,
                    1 => m.insert(at, next() as u8),
                    2 if at < m.len() => {
                        m.remove(at);
                    }
                    _ => {
                        let other = &golden[next() as usize % golden.len()];
                        let from = next() as usize % (other.len() + 1);
                        m.truncate(at);
                        m.extend_from_slice(&other[from..]);
                    }
                }
            }
            m
        };
        match protocol::decode::<Reply>(&s.handle(&bytes)).expect("every reply decodes") {
            Reply::Error(e) => assert_ne!(e.code, codes::INTERNAL, "{}", e.message),
            Reply::Opened(o) => {
                let Ok(Request::Open(r)) = protocol::decode::<Request>(&bytes) else {
                    panic!("only an open opens")
                };
                s.drop_client(r.client);
                assert!(!s.sessions.contains_key(&o.session));
            }
            _ => {}
        }
    }
}

#[test]
fn a_panic_while_handling_closes_that_session_only_and_the_server_goes_on() {
    let mut s = service(4);
    let a = open(&mut s, 1, 1, 3);
    let b = open(&mut s, 2, 1, 3);
    let poke = protocol::encode(&Request::Step(Step {
        session: a.session,
        client: 1,
        actions: vec![0.0; a.action_size as usize],
    }));
    let e = error_of(&s.handle_with(&poke, |_, _| panic!("injected failure")));
    assert_eq!((e.code, e.fatal), (codes::INTERNAL, true));
    assert!(e.message.contains("injected failure") && e.message.contains("closed"));
    let gone = error_of(&s.handle(&poke));
    assert_eq!(gone.code, codes::UNKNOWN_SESSION);
    // The other session steps as if nothing happened.
    let c = open(&mut s, 3, 1, 3);
    assert_eq!(
        step_zeros(&mut s, &b, 2).observation,
        step_zeros(&mut s, &c, 3).observation
    );
}

#[test]
fn a_gone_client_loses_its_sessions_and_only_those() {
    let mut s = service(4);
    let a = open(&mut s, 1, 1, 3);
    let b = open(&mut s, 1, 1, 4);
    let c = open(&mut s, 2, 1, 3);
    let mut freed = s.drop_client(1);
    freed.sort_unstable();
    assert_eq!(freed, vec![a.session, b.session]);
    assert_eq!(s.sessions.len(), 1);
    step_zeros(&mut s, &c, 2);
    assert!(s.drop_client(99).is_empty());
}

#[test]
fn sessions_with_one_config_share_one_reference() {
    let mut s = service(4);
    let a = open(&mut s, 1, 1, 3);
    let _b = open(&mut s, 2, 1, 4);
    assert_eq!(s.references.len(), 1);
    let longer = Request::Open(Open {
        protocol_version: protocol::PROTOCOL_VERSION,
        client: 3,
        num_envs: 1,
        seed: 1,
        task_overrides: "episode_length_s = 4.0".into(),
    });
    assert!(matches!(ask(&mut s, &longer), Reply::Opened(_)));
    assert_eq!(
        s.references.len(),
        2,
        "another episode length: another reference"
    );
    let shared = &s.sessions[&a.session].batch.shared().clips[0].reference;
    assert_eq!(Arc::strong_count(shared), 3, "the cache and two sessions");
}

#[test]
fn a_session_imitates_the_clips_its_config_names() {
    let mut s = service(6);
    let open = |clips: &str| Open {
        protocol_version: protocol::PROTOCOL_VERSION,
        client: 1,
        num_envs: 6,
        seed: 2,
        task_overrides: format!("clips = {{ {clips} }}\n"),
    };
    let reply = open_with(&mut s, open(""));
    let Reply::Opened(one) = reply else {
        panic!("no clips named: the default clip: {reply:?}")
    };
    assert_eq!(one.clips, ["humanoid3d_walk"]);
    let Reply::Opened(two) = open_with(&mut s, open("humanoid3d_walk = 1.0, humanoid3d_run = 3.0"))
    else {
        panic!("two served clips")
    };
    assert_eq!(two.clips, ["humanoid3d_run", "humanoid3d_walk"]);
    assert_eq!(
        two.observation_size,
        one.observation_size + 2,
        "the clip, one-hot, joins the observation"
    );
    assert_eq!(s.references.len(), 2, "the walk's reference is shared");
    let mut seen = [0usize; 2];
    for _ in 0..60 {
        let Reply::Stepped(r) = ask(
            &mut s,
            &Request::Step(Step {
                session: two.session,
                client: 1,
                actions: vec![0.0; 6 * two.action_size as usize],
            }),
        ) else {
            panic!("a step")
        };
        for c in r.clip {
            seen[c as usize] += 1;
        }
    }
    assert!(
        seen[0] > 0 && seen[1] > 0,
        "both clips are imitated: {seen:?}"
    );
    let Reply::Error(e) = open_with(&mut s, open("humanoid3d_moonwalk = 1.0")) else {
        panic!("an unknown clip is refused")
    };
    assert_eq!(e.code, codes::BAD_REQUEST);
    assert!(
        e.message.contains("clips.humanoid3d_moonwalk") && e.message.contains("humanoid3d_run"),
        "{}",
        e.message
    );
}

fn open_with(s: &mut Service, o: Open) -> Reply {
    ask(s, &Request::Open(o))
}

fn code(reply: &Reply) -> (u32, bool) {
    match reply {
        Reply::Error(e) => (e.code, e.fatal),
        other => panic!("expected an error reply, got {other:?}"),
    }
}

#[test]
fn every_error_code_on_encoded_requests() {
    let mut s = service(4);
    let valid = Open {
        protocol_version: protocol::PROTOCOL_VERSION,
        client: 1,
        num_envs: 2,
        seed: 0,
        task_overrides: String::new(),
    };
    // 1 MALFORMED: bytes that are no request.
    assert_eq!(error_of(&s.handle(&[9, 9, 9])).code, codes::MALFORMED);
    // 2 TOO_LARGE: over the message limit (64 KiB here).
    assert_eq!(
        error_of(&s.handle(&vec![0; 1 << 17])).code,
        codes::TOO_LARGE
    );
    // 3 VERSION.
    let old = Open {
        protocol_version: 1,
        ..valid.clone()
    };
    assert_eq!(code(&open_with(&mut s, old)), (codes::VERSION, true));
    // 7 CAPACITY: too many envs, then too many sessions.
    let big = Open {
        num_envs: 5,
        ..valid.clone()
    };
    assert_eq!(code(&open_with(&mut s, big)), (codes::CAPACITY, false));
    let o = open(&mut s, 1, 2, 0);
    for k in 0..3 {
        open(&mut s, 10 + k, 1, k);
    }
    assert_eq!(
        code(&open_with(&mut s, valid.clone())),
        (codes::CAPACITY, false)
    );
    // 6 BAD_REQUEST: a wrong action count, NaN, overrides that are not TOML.
    let step = |actions: Vec<f32>, client| {
        Request::Step(Step {
            session: o.session,
            client,
            actions,
        })
    };
    assert_eq!(
        code(&ask(&mut s, &step(vec![0.0; 3], 1))),
        (codes::BAD_REQUEST, false)
    );
    let mut nan = vec![0.0; (o.num_envs * o.action_size) as usize];
    nan[4] = f32::NAN;
    assert_eq!(
        code(&ask(&mut s, &step(nan, 1))),
        (codes::BAD_REQUEST, false)
    );
    // 5 NOT_YOURS: another client's session.
    let zeros = vec![0.0; (o.num_envs * o.action_size) as usize];
    assert_eq!(
        code(&ask(&mut s, &step(zeros.clone(), 2))),
        (codes::NOT_YOURS, false)
    );
    // 4 UNKNOWN_SESSION: closed.
    ask(
        &mut s,
        &Request::Close(Close {
            session: o.session,
            client: 1,
        }),
    );
    assert_eq!(
        code(&ask(&mut s, &step(zeros, 1))),
        (codes::UNKNOWN_SESSION, true)
    );
    let toml = Open {
        task_overrides: "[reward\n".into(),
        ..valid
    };
    assert_eq!(code(&open_with(&mut s, toml)), (codes::BAD_REQUEST, false));
    // 8 INTERNAL: a_panic_while_handling_closes_that_session_only_and_the_server_goes_on.
}

#[test]
fn leases_expire_on_the_clock_and_a_request_renews_them() {
    let mut s = service(2);
    let (a, b) = (open(&mut s, 1, 1, 0), open(&mut s, 2, 1, 0));
    let lease = Duration::from_secs(600);
    let start = Instant::now();
    assert!(s.expire_at(start + lease / 2).is_empty());
    // A request half a lease later renews a's lease; b's is not renewed.
    std::thread::sleep(Duration::from_millis(20));
    step_zeros(&mut s, &a, 1);
    assert_eq!(
        s.expire_at(start + lease + Duration::from_millis(10)),
        vec![b.session]
    );
    let gone = ask(
        &mut s,
        &Request::Step(Step {
            session: b.session,
            client: 2,
            actions: vec![0.0; b.action_size as usize],
        }),
    );
    assert_eq!(code(&gone), (codes::UNKNOWN_SESSION, true));
    step_zeros(&mut s, &a, 1);
    assert_eq!(s.expire_at(Instant::now() + lease * 2), vec![a.session]);
    assert_eq!(s.capacity(), 4 * 2, "every slot is free again");
}

#[test]
fn a_new_configuration_s_reference_is_built_by_a_job_outside_the_service() {
    let mut s = service(2);
    let open = |overrides: &str| {
        protocol::encode(&Request::Open(Open {
            protocol_version: protocol::PROTOCOL_VERSION,
            client: 1,
            num_envs: 1,
            seed: 0,
            task_overrides: overrides.into(),
        }))
    };
    // Not an Open, or an Open whose reference is cached: nothing to build.
    assert!(s.reference_job(&[1, 2, 3]).is_none());
    let first = s.reference_job(&open("")).expect("nothing is cached yet");
    s.add_references(first.build());
    assert!(s.reference_job(&open("")).is_none());
    assert!(matches!(
        protocol::decode::<Reply>(&s.handle(&open(""))),
        Ok(Reply::Opened(_))
    ));
    // Another lookahead is another reference; a reward override is not.
    assert!(s.reference_job(&open("[reward]\nsigma = 1.0\n")).is_none());
    let other = s
        .reference_job(&open("reference_lookahead = [1, 10]\n"))
        .expect("a new key");
    assert_ne!(other.keys, first.keys);
    // A build that fails is left to the Open, which says why.
    s.add_references(vec![(other.keys[0], None)]);
    assert!(
        s.reference_job(&open("reference_lookahead = [1, 10]\n"))
            .is_some()
    );
}

#[test]
fn an_evaluate_scores_another_simulator_s_states_and_names_a_bad_field() {
    let mut s = service(2);
    let o = open(&mut s, 1, 2, 0);
    let inspect = |s: &mut Service| match ask(
        s,
        &Request::Inspect(protocol::Inspect {
            session: o.session,
            client: 1,
            envs: vec![],
        }),
    ) {
        Reply::Inspected(i) => i,
        r => panic!("{r:?}"),
    };
    let before = inspect(&mut s);
    let nq = o.action_size as usize;
    let wide = |v: &[f32]| v.iter().map(|&x| x as f64).collect::<Vec<f64>>();
    // Both envs' start states, as another simulator would send them, scored by env 1.
    let request = protocol::Evaluate {
        session: o.session,
        client: 1,
        envs: vec![1, 1],
        clip: before.clip.clone(),
        frame: before.frame.clone(),
        base: wide(&before.base),
        base_velocity: wide(&before.base_velocity),
        q: wide(&before.q),
        qd: wide(&before.qd),
        action: vec![0.0; 2 * nq],
        previous_action: vec![0.0; 2 * nq],
    };
    let Reply::Evaluated(e) = ask(&mut s, &Request::Evaluate(request.clone())) else {
        panic!("not evaluated")
    };
    let width = o.observation_size as usize;
    assert_eq!(e.observation.len(), 2 * width);
    assert_eq!(e.terms.len(), 2 * o.terms.len());
    assert_eq!(e.termination, vec![0, 0], "a start state is no fall");
    // The start observations, from states sent as f32: equal to a few parts in a million.
    for (k, (a, b)) in e.observation.iter().zip(&o.observation).enumerate() {
        assert!(
            (a - b).abs() <= 1e-4 * (1.0 + b.abs()),
            "value {k}: {a} vs {b}"
        );
    }
    assert!(e.reward.iter().all(|&r| r > 0.5), "{:?}", e.reward);
    // Nothing moved: the envs are where they were.
    assert_eq!(inspect(&mut s), before);
    let short = protocol::Evaluate {
        qd: vec![0.0; 2 * nq - 1],
        ..request.clone()
    };
    let Reply::Error(err) = ask(&mut s, &Request::Evaluate(short)) else {
        panic!("accepted")
    };
    assert_eq!((err.code, err.fatal), (codes::BAD_REQUEST, false));
    assert!(
        err.message
            .contains("Evaluate.qd: 37 values; expected 2 states"),
        "{}",
        err.message
    );
    let mut nan = request.clone();
    nan.q[nq + 3] = f64::NAN;
    let Reply::Error(err) = ask(&mut s, &Request::Evaluate(nan)) else {
        panic!("accepted")
    };
    assert!(
        err.message.contains("state joint positions (state 1)")
            && err.message.contains("value 3 is NaN"),
        "{}",
        err.message
    );
    let mut turned = request;
    turned.base[6] = 2.0;
    let Reply::Error(err) = ask(&mut s, &Request::Evaluate(turned)) else {
        panic!("accepted")
    };
    assert!(
        err.message.contains("expected a unit quaternion"),
        "{}",
        err.message
    );
    step_zeros(&mut s, &o, 1);
}
