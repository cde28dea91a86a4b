//! Particle snapshots: CSV, and legacy VTK polydata that ParaView opens directly.

use crate::dem::State;
use std::fmt::Write as _;

pub fn csv(state: &State, t: f64) -> String {
    let mut s = format!(
        "# t = {t:e} s; box floor z = {:e} m\nid,x,y,z,vx,vy,vz,wx,wy,wz\n",
        state.box_z
    );
    for (i, ((x, v), w)) in state
        .positions
        .iter()
        .zip(&state.velocities)
        .zip(&state.spins)
        .enumerate()
    {
        let _ = writeln!(
            s,
            "{i},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z
        );
    }
    s
}

pub fn vtk(state: &State, t: f64, radius: f64) -> String {
    let n = state.positions.len();
    let mut s = format!("# vtk DataFile Version 3.0\npdamp particles t={t:e} s\nASCII\nDATASET POLYDATA\nPOINTS {n} double\n");
    for x in &state.positions {
        let _ = writeln!(s, "{:e} {:e} {:e}", x.x, x.y, x.z);
    }
    let _ = writeln!(s, "VERTICES {n} {}", 2 * n);
    for i in 0..n {
        let _ = writeln!(s, "1 {i}");
    }
    let _ = write!(
        s,
        "POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default\n"
    );
    for _ in 0..n {
        let _ = writeln!(s, "{radius:e}");
    }
    let _ = writeln!(s, "VECTORS velocity double");
    for v in &state.velocities {
        let _ = writeln!(s, "{:e} {:e} {:e}", v.x, v.y, v.z);
    }
    s
}
