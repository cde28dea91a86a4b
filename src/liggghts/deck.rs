//! Decks, data files and the box mesh, written from a pdamp scene and state.

use crate::dem::State;
use crate::liggghts::mapping::coefficients;
use crate::liggghts::Peer;
use crate::scene::Clamp;
use crate::scene::{Motion, Scene};
use std::fmt::Write as _;

/// A LAMMPS-style data file (atom_style granular / sphere): id type diameter density x y z,
/// and Velocities: id vx vy vz wx wy wz. Type 1 is particles (type 2 is reserved for walls).
pub fn data_file(scene: &Scene, state: &State) -> String {
    data_file_with(scene, state, None)
}

/// The coupled box's stand-in for LIGGGHTS (SPEC §4): a point mass M, atom N+1 of type 2,
/// outside the box and out of every contact, at the box's height and velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proxy {
    pub mass_kg: f64,
    pub z_m: f64,
    pub v_z_m_s: f64,
}

impl Proxy {
    /// Its diameter, m; any size works (it touches nothing), this one fits the domain's margin.
    pub const DIAMETER_M: f64 = 0.01;

    /// Its position: beside the box (x beyond the +x wall, inside the domain margin).
    pub fn xy(scene: &Scene) -> (f64, f64) {
        (scene.enclosure.lx_m + 0.01, 0.5 * scene.enclosure.ly_m)
    }
}

/// [`data_file`] with an optional proxy atom appended.
pub fn data_file_with(scene: &Scene, state: &State, proxy: Option<Proxy>) -> String {
    let b = &scene.enclosure;
    let pad = 0.02;
    let (zmin, zmax) = domain_z(scene);
    let mut s = format!(
        "pdamp {} state for scene {}\n\n{} atoms\n2 atom types\n\n{:e} {:e} xlo xhi\n{:e} {:e} ylo yhi\n{:e} {:e} zlo zhi\n\nAtoms\n\n",
        env!("CARGO_PKG_VERSION"),
        scene.hash(),
        state.positions.len() + usize::from(proxy.is_some()),
        -pad, b.lx_m + pad, -pad, b.ly_m + pad, zmin, zmax
    );
    let d = 2.0 * scene.particles.radius_m;
    for (i, x) in state.positions.iter().enumerate() {
        let _ = writeln!(
            s,
            "{} 1 {d:e} {:e} {:e} {:e} {:e}",
            i + 1,
            scene.particles.density_kg_m3,
            x.x,
            x.y,
            x.z
        );
    }
    let n = state.positions.len();
    if let Some(p) = proxy {
        let d = Proxy::DIAMETER_M;
        let density = p.mass_kg / (std::f64::consts::PI / 6.0 * d * d * d);
        let (x, y) = Proxy::xy(scene);
        let _ = writeln!(s, "{} 2 {d:e} {density:e} {x:e} {y:e} {:e}", n + 1, p.z_m);
    }
    s.push_str("\nVelocities\n\n");
    for (i, (v, w)) in state.velocities.iter().zip(&state.spins).enumerate() {
        let _ = writeln!(
            s,
            "{} {:e} {:e} {:e} {:e} {:e} {:e}",
            i + 1,
            v.x,
            v.y,
            v.z,
            w.x,
            w.y,
            w.z
        );
    }
    if let Some(p) = proxy {
        let _ = writeln!(s, "{} 0e0 0e0 {:e} 0e0 0e0 0e0", n + 1, p.v_z_m_s);
    }
    s
}

/// Vertical extent of the simulation domain: the box's travel plus a margin.
fn domain_z(scene: &Scene) -> (f64, f64) {
    let travel = scene.primary.prescribed_amplitude_m.abs().max(0.15);
    (-travel - 0.02, scene.enclosure.lz_m + travel + 0.02)
}

/// The six walls as an ASCII STL of 12 triangles, normals pointing into the box.
pub fn box_stl(scene: &Scene, floor_z: f64) -> String {
    let b = &scene.enclosure;
    let (x1, y1, z0, z1) = (b.lx_m, b.ly_m, floor_z, floor_z + b.lz_m);
    let c = |i: usize| -> [f64; 3] {
        [
            if i & 1 != 0 { x1 } else { 0.0 },
            if i & 2 != 0 { y1 } else { 0.0 },
            if i & 4 != 0 { z1 } else { z0 },
        ]
    };
    // Each face as two triangles (corner indices: bit0 x, bit1 y, bit2 z).
    let faces: [[usize; 4]; 6] = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut s = String::from("solid box\n");
    for f in faces {
        for tri in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
            s.push_str(" facet normal 0 0 0\n  outer loop\n");
            for k in tri {
                let p = c(k);
                let _ = writeln!(s, "   vertex {:e} {:e} {:e}", p[0], p[1], p[2]);
            }
            s.push_str("  endloop\n endfacet\n");
        }
    }
    s.push_str("endsolid box\n");
    s
}

/// A benchmark deck: the scene's contact law and box, fixed or prescribed (wiggle), run for
/// `steps` with no output beyond the timing line.
pub fn bench_deck(peer: Peer, scene: &Scene, steps: u64) -> String {
    let deck = match peer {
        Peer::Liggghts => liggghts_deck(scene, steps),
        Peer::Lammps => lammps_deck(scene, steps),
    };
    // The bed lies on the floor of a box taller than the bed. Left to choose, both codes split
    // two ranks' domains in z ("1 by 1 by 2 MPI processor grid"), so one rank held every grain
    // and the other waited (BENCHMARKS, 2026-12-22, fourth session); split in x and y only.
    let (comment, rest) = deck.split_once('\n').expect("a deck has lines");
    format!("{comment}\nprocessors * * 1\n{rest}")
}

/// The wiggle of both codes is z = A sin(ωt); pdamp's prescribed motion with φ = −π/2.
fn wiggle(scene: &Scene) -> Option<(f64, f64)> {
    (scene.primary.motion == Motion::Prescribed).then(|| {
        (
            scene.primary.prescribed_amplitude_m,
            1.0 / scene.excitation.frequency_hz,
        )
    })
}

/// The part of every LIGGGHTS deck that states the physics: atoms read from
/// `particles.data`, the SPEC §4 coefficients, the pair style with the clamp as `limitForce`,
/// the time step, and gravity when the scene has it.
pub fn liggghts_preamble(scene: &Scene) -> String {
    preamble(scene, "all")
}

/// [`liggghts_preamble`] for a deck with a proxy atom: gravity on the grains only (group
/// `grains`, type 1; the proxy is group `proxy`, type 2), and no pair ever formed with the
/// proxy (`neigh_modify exclude type 1 2`).
pub fn liggghts_preamble_with_proxy(scene: &Scene) -> String {
    preamble(scene, "grains")
}

fn preamble(scene: &Scene, gravity_group: &str) -> String {
    let c = coefficients(scene);
    let skin = crate::dem::neighbours::SKIN_FRACTION * scene.particles.radius_m;
    let mut s = format!(
        "# LIGGGHTS deck written by pdamp {} for scene {} (SPEC §4 mapping)\n\
atom_style granular\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\nunits si\n\
read_data particles.data\nneighbor {skin:e} bin\nneigh_modify delay 0\n\
fix m1 all property/global kn peratomtypepair 2 {kn:e} {kn:e} {kn:e} {kn:e}\n\
fix m2 all property/global kt peratomtypepair 2 0 0 0 0\n\
fix m3 all property/global gamman peratomtypepair 2 {gnpp:e} {gnpw:e} {gnpw:e} {gnpw:e}\n\
fix m4 all property/global gammat peratomtypepair 2 {gtpp:e} {gtpw:e} {gtpw:e} {gtpw:e}\n\
fix m5 all property/global coefficientFriction peratomtypepair 2 {mu} {mu} {mu} {mu}\n\
pair_style gran model hertz/stiffness tangential no_history limitForce {limit}\npair_coeff * *\n\
timestep {dt:e}\n",
        env!("CARGO_PKG_VERSION"), scene.hash(),
        kn = c.kn, gnpp = c.gamman_pp, gnpw = c.gamman_pw, gtpp = c.gammat_pp, gtpw = c.gammat_pw, mu = c.friction,
        limit = limit_force(scene), dt = scene.run.dt_s,
    );
    if gravity_group != "all" {
        s += "group grains type 1\ngroup proxy type 2\nneigh_modify exclude type 1 2\n";
    }
    if scene.physics.gravity_m_s2 > 0.0 {
        let _ = writeln!(
            s,
            "fix gravi {gravity_group} gravity {:e} vector 0.0 0.0 -1.0",
            scene.physics.gravity_m_s2
        );
    }
    s
}

/// The box as a mesh (`box.stl`, type 2) and the wall contacts with the same law.
pub fn liggghts_walls(scene: &Scene) -> String {
    walls(scene, "all")
}

/// [`liggghts_walls`] touching the grains only (not the proxy).
pub fn liggghts_walls_for_grains(scene: &Scene) -> String {
    walls(scene, "grains")
}

fn walls(scene: &Scene, group: &str) -> String {
    format!(
        "fix box all mesh/surface/stress file box.stl type 2\n\
fix walls {group} wall/gran model hertz/stiffness tangential no_history mesh n_meshes 1 meshes box limitForce {}\n",
        limit_force(scene)
    )
}

fn limit_force(scene: &Scene) -> &'static str {
    if scene.contact.clamp == Clamp::On {
        "on"
    } else {
        "off"
    }
}

fn liggghts_deck(scene: &Scene, steps: u64) -> String {
    let mut s = liggghts_preamble(scene) + &liggghts_walls(scene);
    if let Some((a, period)) = wiggle(scene) {
        let _ = writeln!(
            s,
            "fix shake all move/mesh mesh box wiggle amplitude 0 0 {a:e} period {period:e}"
        );
    }
    let _ = write!(
        s,
        "fix integr all nve/sphere\nthermo 100000\nthermo_modify lost error norm no\nrun {steps}\n"
    );
    s
}

fn lammps_deck(scene: &Scene, steps: u64) -> String {
    let c = coefficients(scene);
    let skin = crate::dem::neighbours::SKIN_FRACTION * scene.particles.radius_m;
    let b = &scene.enclosure;
    let xgt = if scene.contact.normal_damping > 0.0 {
        scene.contact.shear_damping / scene.contact.normal_damping
    } else {
        0.0
    };
    let limit = if scene.contact.clamp == Clamp::On {
        " limit_damping"
    } else {
        ""
    };
    let wig = wiggle(scene)
        .map(|(a, p)| format!(" wiggle z {a:e} {p:e}"))
        .unwrap_or_default();
    let wall = |style: &str| {
        format!(
            "granular hertz {kn:e} {gn:e} damping viscoelastic tangential linear_nohistory {xgt} {mu}{limit} {style}",
            kn = c.kn, gn = c.gamman_pw, mu = c.friction
        )
    };
    format!(
        "# LAMMPS deck written by pdamp {} for scene {} (SPEC §4 mapping)\n\
atom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncomm_modify vel yes\nunits si\n\
read_data particles.data\n\
neighbor {skin:e} bin\nneigh_modify delay 0\n\
pair_style granular\n\
pair_coeff * * hertz/material {e:e} {gn:e} {nu} damping viscoelastic tangential linear_nohistory {xgt} {mu}{limit}\n\
timestep {dt:e}\n\
fix gravi all gravity {g:e} vector 0.0 0.0 -1.0\n\
fix wx all wall/gran {wx}\nfix wy all wall/gran {wy}\nfix wz all wall/gran {wz}{wig}\n\
fix integr all nve/sphere\nthermo 100000\nthermo_modify lost error norm no\nrun {steps}\n",
        env!("CARGO_PKG_VERSION"), scene.hash(),
        e = c.youngs, gn = c.gamman_pp, nu = c.poisson, mu = c.friction, dt = scene.run.dt_s, g = scene.physics.gravity_m_s2,
        wx = wall(&format!("xplane 0.0 {:e}", b.lx_m)),
        wy = wall(&format!("yplane 0.0 {:e}", b.ly_m)),
        wz = wall(&format!("zplane 0.0 {:e}", b.lz_m)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two ranks must split the box across the bed, not along its height: every bench deck
    /// fixes the processor grid's z count at 1 before the box is read. Catches a deck that
    /// lets one rank hold every grain, which made the peers' `mpirun -np 2` no faster than one
    /// process.
    #[test]
    fn bench_decks_do_not_split_the_bed_in_z() {
        let scene = Scene::paper();
        for peer in [Peer::Liggghts, Peer::Lammps] {
            let deck = bench_deck(peer, &scene, 10);
            let grid = deck.find("\nprocessors * * 1\n").expect("a processor grid");
            let data = deck.find("\nread_data ").expect("the grains are read");
            assert!(
                grid < data,
                "{}: the grid must come before the box",
                peer.name()
            );
        }
    }
}
