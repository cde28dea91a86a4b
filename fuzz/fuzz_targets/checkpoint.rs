//! Checkpoints: any bytes either read as a checkpoint whose checksum, scene, counts and numbers
//! hang together, from which an engine resumes, or give an error naming the file; never a
//! panic or a hang. Mutated bytes almost never keep a valid checksum, so each input is also
//! tried re-sealed with the checksum of its payload, to reach the checks behind it.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pdamp::dem::ReferenceEngine;
use pdamp::io::checkpoint::{parse, Checkpoint};
use pdamp::scene::{fnv1a, Scene};

fn check(text: &str) {
    match parse(text, "checkpoint.json") {
        Ok(cp) => {
            let scene = Scene::from_toml(&cp.scene_toml).expect("parse checked the scene");
            ReferenceEngine::resume(&scene, cp.state(), cp.carry.clone()).expect("counts were checked");
        }
        Err(e) => assert!(
            e.to_string().starts_with("checkpoint.json"),
            "error does not name the file: {e}"
        ),
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    check(text);
    let Ok(file) = serde_json::from_str::<serde_json::Value>(text) else {
        return;
    };
    let Ok(cp) = serde_json::from_value::<Checkpoint>(file["payload"].clone()) else {
        return;
    };
    let body = serde_json::to_string(&cp).unwrap();
    check(&format!(
        "{{\"checksum\":\"{:016x}\",\"payload\":{body}}}",
        fnv1a(body.as_bytes())
    ));
});
