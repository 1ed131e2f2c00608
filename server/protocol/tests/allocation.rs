//! No decode allocates more than the message limit, whatever lengths the bytes claim: every
//! single-byte change and truncation of every golden message decoded under a 4 KiB limit, heap
//! measured by dhat (one test in this binary: dhat's profiler is process-wide).

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

use kinecorr_protocol::{Reply, Request, decode_bounded};

#[test]
fn no_decode_allocates_more_than_the_limit() {
    let _profiler = dhat::Profiler::builder().testing().build();
    let path =
        std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo test"))
            .join("../../tests/golden/protocol.json");
    let text = std::fs::read_to_string(path).unwrap();
    let messages: Vec<Vec<u8>> = text
        .lines()
        .filter_map(|l| {
            let hex = l
                .trim()
                .trim_end_matches(',')
                .split_once(": ")?
                .1
                .trim_matches('"');
            Some(
                (0..hex.len())
                    .step_by(2)
                    .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
                    .collect(),
            )
        })
        .collect();
    assert_eq!(messages.len(), 13);
    let mut inputs = vec![hex(
        "0000000002000000b97f69f7a7ef9a44020000000300d900000000000000000000740000",
    )];
    for m in &messages {
        for end in 0..m.len() {
            inputs.push(m[..end].to_vec());
        }
        for at in 0..m.len() {
            for b in [0x00, 0x01, 0x7f, 0x80, 0xfe, 0xff, m[at] ^ 0x55] {
                let mut c = m.clone();
                c[at] = b;
                inputs.push(c);
            }
        }
    }
    const LIMIT: usize = 4096;
    let mut worst = 0;
    for input in &inputs {
        let before = dhat::HeapStats::get();
        let _ = decode_bounded::<Request>(input, LIMIT);
        let _ = decode_bounded::<Reply>(input, LIMIT);
        let after = dhat::HeapStats::get();
        // Bytes allocated during the two decodes (a peak cannot exceed the total).
        worst = worst.max(after.total_bytes - before.total_bytes);
    }
    assert!(worst as usize <= LIMIT, "a decode allocated {worst} bytes");
    assert!(
        worst > 0,
        "the decodes allocate something: the measurement sees them"
    );
}

fn hex(h: &str) -> Vec<u8> {
    (0..h.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&h[i..i + 2], 16).unwrap())
        .collect()
}
