//! LIGGGHTS dumps: any text either reads as frames of exactly two atoms with finite values,
//! or gives an error naming the file; never a panic or a hang.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pdamp::liggghts::cases::parse_dump;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match parse_dump(text, "traj.dump", 2, 8.75e-8) {
        Ok(tr) => {
            assert!(tr.x.iter().all(|f| f.len() == 2));
            assert!(tr.x.iter().flatten().all(|p| p.iter().all(|c| c.is_finite())));
        }
        Err(e) => assert!(e.to_string().starts_with("traj.dump"), "error does not name the file: {e}"),
    }
});
