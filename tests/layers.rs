//! The source tree reads top-down (issue 15): `cli` → `study` → `liggghts` → `io` →
//! (`dem`, `analysis`, `models`, `accuracy`, `systems`) → (`scene`, `sdof`, `parallel`).
//! Invariants: no two source files import each other, and no module imports one above its
//! layer. Catches: a helper put where it is convenient rather than where it belongs (the three
//! import cycles of commit bd22a69, `io` calling the studies).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file under src/: src/dem/mod.rs → [dem], src/io/plot.rs → [io, plot].
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect();
    if parts
        .last()
        .is_some_and(|l| l == "mod" || l == "lib" || l == "main")
    {
        parts.pop();
    }
    parts
}

/// The source files each file refers to through `crate::…` paths (comments excluded).
fn imports() -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| module_of(&src, f)).collect();
    let mut out = BTreeMap::new();
    for f in &files {
        let me = module_of(&src, f);
        let text = std::fs::read_to_string(f).unwrap();
        let mut deps = BTreeSet::new();
        for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
            let code = line.split("//").next().unwrap_or("");
            for (k, _) in code.match_indices("crate::") {
                let rest = &code[k + "crate::".len()..];
                let path: Vec<String> = rest
                    .split("::")
                    .map(|s| {
                        s.chars()
                            .take_while(|c| {
                                c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_'
                            })
                            .collect::<String>()
                    })
                    .take_while(|s| !s.is_empty())
                    .collect();
                // The longest prefix that is a module file.
                if let Some(m) = (1..=path.len())
                    .rev()
                    .map(|n| path[..n].to_vec())
                    .find(|p| modules.contains(p))
                {
                    if m != me {
                        deps.insert(m);
                    }
                }
            }
        }
        out.insert(me, deps);
    }
    out
}

#[test]
fn no_two_files_import_each_other() {
    let g = imports();
    let mut cycles = Vec::new();
    for (a, deps) in &g {
        for b in deps {
            if a < b && g.get(b).is_some_and(|d| d.contains(a)) {
                cycles.push(format!("{} <-> {}", a.join("::"), b.join("::")));
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "files that import each other: {cycles:?}"
    );
}

#[test]
fn no_module_imports_one_above_its_layer() {
    let layer = |m: &[String]| -> usize {
        match m.first().map(|s| s.as_str()) {
            Some("cli") => 6,
            Some("study") => 5,
            Some("liggghts") => 4,
            Some("io") => 3,
            Some("dem" | "analysis" | "models" | "accuracy" | "systems") => 2,
            _ => 1, // scene, sdof, parallel, the crate root
        }
    };
    let mut wrong = Vec::new();
    for (a, deps) in imports() {
        for b in deps {
            // scene.rs names two constants of the core it describes (the clamp option and the
            // engine revision in its preparation hash); that is data, not a call upwards.
            let allowed = a == ["scene"] && (b == ["dem"] || b == ["dem", "contact"]);
            if layer(&b) > layer(&a) && !allowed {
                wrong.push(format!("{} imports {}", a.join("::"), b.join("::")));
            }
        }
    }
    assert!(wrong.is_empty(), "imports against the layers: {wrong:?}");
}
