//! Scene TOML: any text either parses to a scene that passes validation and survives a
//! round trip through `to_toml`, or gives an error; never a panic or a hang.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pdamp::scene::Scene;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(scene) = Scene::from_toml(text) {
        let again = Scene::from_toml(&scene.to_toml()).expect("a parsed scene re-parses");
        assert_eq!(again.hash(), scene.hash(), "round trip changed the scene");
    }
});
