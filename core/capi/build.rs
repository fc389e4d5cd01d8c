//! Writes `OUT_DIR/shapes.rs`: the skill shapes (joints x basis functions) this library decodes.
//!
//! `REPRISE_SHAPES` at build time names them, e.g. `REPRISE_SHAPES=3x6,7x8,1x8` (a firmware keeps
//! only its robot's: every shape adds its replay code to flash); unset, every shape of 1 to
//! `MAX_JOINTS` joints and 4 to `MAX_BASIS` basis functions per joint is built.

use std::fmt::Write as _;
use std::{env, fs, path::PathBuf};

const MAX_JOINTS: usize = 8;
const MAX_BASIS: usize = 16;

fn main() -> Result<(), String> {
    println!("cargo:rerun-if-env-changed=REPRISE_SHAPES");
    let shapes: Vec<(usize, usize)> = match env::var("REPRISE_SHAPES") {
        Ok(list) if !list.trim().is_empty() => {
            let mut out = Vec::new();
            for item in list.split(',') {
                let item = item.trim();
                let (j, b) = item
                    .split_once('x')
                    .ok_or(format!("REPRISE_SHAPES item {item:?} is not JxB, e.g. 3x6"))?;
                let j: usize = j
                    .parse()
                    .map_err(|e| format!("REPRISE_SHAPES item {item:?}: joints: {e}"))?;
                let b: usize = b
                    .parse()
                    .map_err(|e| format!("REPRISE_SHAPES item {item:?}: basis: {e}"))?;
                if !(1..=MAX_JOINTS).contains(&j) || !(2..=MAX_BASIS).contains(&b) {
                    return Err(format!(
                        "REPRISE_SHAPES item {item:?}: joints must be 1-{MAX_JOINTS} and basis \
                         functions 2-{MAX_BASIS}"
                    ));
                }
                if out.contains(&(j, b)) {
                    return Err(format!("REPRISE_SHAPES names {item} twice"));
                }
                out.push((j, b));
            }
            out
        }
        _ => (1..=MAX_JOINTS)
            .flat_map(|j| (4..=MAX_BASIS).map(move |b| (j, b)))
            .collect(),
    };
    let mut src = String::from("shapes! {\n");
    for (i, (j, b)) in shapes.iter().enumerate() {
        let _ = writeln!(src, "    J{j}B{b} = ({j}, {b}, {i}),");
    }
    src.push_str("}\n");
    let out = PathBuf::from(env::var("OUT_DIR").map_err(|e| e.to_string())?);
    fs::write(out.join("shapes.rs"), src).map_err(|e| e.to_string())?;
    Ok(())
}
