//! Fuzz the case reader: any bytes, as a case file and as `--set` overrides,
//! go through parse, overrides, resolve and validate. It must never panic, and
//! a refusal is always one line. Run (nightly, cargo-fuzz):
//!     cargo +nightly fuzz run case_parser -- -max_total_time=300
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    // The first line doubles as an override, the rest as the case file.
    let (first, rest) = text.split_once('\n').unwrap_or((&text, ""));
    for (case, overrides) in [(text.as_ref(), vec![]), (rest, vec![first.to_string()])] {
        if let Err(e) = sph_io::parse_case(case, "fuzz.toml", &overrides) {
            assert_eq!(e.to_string().lines().count(), 1, "{e}");
        }
    }
});
