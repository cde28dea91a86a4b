//! Committed LIGGGHTS reference files: any text either reads with a provenance hash and finite
//! values, or gives an error naming the file; never a panic or a hang.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pdamp::liggghts::committed::parse_text;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match parse_text(text, "case.csv") {
        Ok(r) => {
            assert!(!r.input_hash.is_empty());
            assert!(r.values.iter().all(|(_, v)| v.is_finite()));
        }
        Err(e) => assert!(e.to_string().starts_with("case.csv"), "error does not name the file: {e}"),
    }
});
