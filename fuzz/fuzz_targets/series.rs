//! Time-series tables (CSV and TISEAN-style columns): any text either parses, and every
//! column read from it is finite, or gives an error; never a panic or a hang.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pdamp::io::series::{Column, Table};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(table) = Table::parse(text) {
        for c in 0..4 {
            if let Ok(v) = table.column(&Column::Index(c)) {
                assert!(v.iter().all(|x| x.is_finite()), "a non-finite value was read");
            }
        }
        let _ = table.column(&Column::Name("z_com".into()));
    }
});
