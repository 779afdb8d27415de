//! A light tetrahedral mesh optimisation of ours, applied after TetGen: smart
//! smoothing of interior nodes. A node moves towards the average of the
//! positions that would make each tetrahedron around it regular, and only when
//! the worst γ around it improves (or stays and the average γ improves), so no
//! element gets worse than the worst one it touches, none inverts, and the
//! boundary (the surface mesh) never moves.

use crate::log;
use crate::mesh::vec3::Point;
use crate::mesh::vec3::{cross, dot, norm, sub};

use super::flips::{improve_topology_near, node_balls, quality};
use super::insert::insert_at_slivers;
use super::split::split_slivers;
use super::tet::ideal_apex;

/// Tetrahedra below this γ are worked on by the flips (a higher threshold
/// costs several times more and leaves the same worst γ).
const FLIP_BELOW: f64 = 0.5;
/// Rounds of flips + smoothing sweeps; the sliver repair runs in the second.
const ROUNDS: usize = 3;
/// Sweeps of the flips per round (later sweeps only revisit what changed).
const FLIP_PASSES: usize = 4;
/// Smoothing sweeps per round.
const SMOOTH_SWEEPS: usize = 1;
/// The last round flips up to this γ: it lifts the mean of thin bodies where
/// most tetrahedra touch the fixed surface (the implant's mean γ sits at
/// the 0.70 target without it).
const LAST_FLIP_BELOW: f64 = 0.6;
/// Tetrahedra still below this γ after the rounds get an edge split, or
/// where none helps, a new node.
const SPLIT_BELOW: f64 = 0.3;

/// The whole pass on positively oriented tetrahedra whose nodes `..first_free`
/// are fixed (the surface): rounds of edge removals / 2-3 flips, smoothing and
/// sliver repair by node moves, then edge splits and node insertions for the
/// slivers that lie on the surface, and a last round reaching further.
/// Returns the new tetrahedra; `nodes` are moved in place, and the new
/// nodes appended.
pub fn optimise(nodes: &mut Vec<Point>, tets: Vec<[u32; 4]>, first_free: usize) -> Vec<[u32; 4]> {
    let mut tets = tets;
    let mut stats = Counts::default();
    let mut active = vec![true; nodes.len()];
    for round in 0..ROUNDS {
        let changes = optimise_round(
            nodes,
            &mut tets,
            first_free,
            &mut active,
            round == 1,
            FLIP_BELOW,
            &mut stats,
        );
        if changes == 0 {
            break;
        }
    }
    let clock = std::time::Instant::now();
    let (split, splits) = split_slivers(nodes, tets, SPLIT_BELOW);
    let (grown, inserted) = insert_at_slivers(nodes, split, SPLIT_BELOW);
    tets = grown;
    stats.t_split = clock.elapsed().as_secs_f64();
    // a last round over everything, with the flips reaching further up
    let mut active = vec![true; nodes.len()];
    optimise_round(
        nodes,
        &mut tets,
        first_free,
        &mut active,
        false,
        LAST_FLIP_BELOW,
        &mut stats,
    );
    log::info(&format!(
        "tet optimisation: {} edge removals and {} 2-3 flips ({:.2} s), {} smoothing moves ({:.2} s), {} sliver moves ({:.2} s), {splits} edge splits and {inserted} node insertions ({:.2} s)",
        stats.removals, stats.flips, stats.t_flip, stats.smoothed, stats.t_smooth, stats.moved, stats.t_repair, stats.t_split
    ));
    tets
}

#[derive(Default)]
struct Counts {
    removals: usize,
    flips: usize,
    smoothed: usize,
    moved: usize,
    t_flip: f64,
    t_smooth: f64,
    t_repair: f64,
    t_split: f64,
}

/// One round: flips below `flip_below` near the `active` nodes, optionally the
/// sliver repair, the smoothing sweeps. Updates `active` to the nodes that moved; returns the
/// number of flips.
fn optimise_round(
    nodes: &mut [Point],
    tets: &mut Vec<[u32; 4]>,
    first_free: usize,
    active: &mut Vec<bool>,
    repair: bool,
    flip_below: f64,
    stats: &mut Counts,
) -> usize {
    let before: Vec<Point> = nodes.to_vec();
    let clock = std::time::Instant::now();
    let (next, flips) = improve_topology_near(nodes, tets, flip_below, FLIP_PASSES, active);
    *tets = next;
    stats.removals += flips.edge_removals;
    stats.flips += flips.face_flips;
    stats.t_flip += clock.elapsed().as_secs_f64();
    if repair {
        let clock = std::time::Instant::now();
        stats.moved += repair_slivers(nodes, tets, first_free, 0.3, 3);
        stats.t_repair += clock.elapsed().as_secs_f64();
    }
    let clock = std::time::Instant::now();
    stats.smoothed += smooth_interior(nodes, tets, first_free, SMOOTH_SWEEPS, f64::INFINITY);
    stats.t_smooth += clock.elapsed().as_secs_f64();
    *active = nodes.iter().zip(&before).map(|(a, b)| a != b).collect();
    flips.edge_removals + flips.face_flips
}

/// (worst γ, sum of γ) over a ball of tetrahedra.
fn ball_score(nodes: &[Point], tets: &[[u32; 4]], ball: &[u32]) -> (f64, f64) {
    ball.iter()
        .map(|&t| quality(nodes, tets[t as usize]))
        .fold((f64::INFINITY, 0.0), |(w, s), q| (w.min(q), s + q))
}

/// Smooth the nodes `first_free..` of `nodes` (the others are fixed) whose
/// worst tetrahedron has γ below `below`, `passes` times. Returns the number
/// of accepted moves.
pub fn smooth_interior(
    nodes: &mut [Point],
    tets: &[[u32; 4]],
    first_free: usize,
    passes: usize,
    below: f64,
) -> usize {
    let n = nodes.len();
    let ball = node_balls(tets, n);
    let mut accepted = 0;
    for _ in 0..passes {
        let mut moved = 0;
        for v in first_free..n {
            let my_ball = &ball[v];
            if my_ball.is_empty() {
                continue;
            }
            let score = |nodes: &[Point]| ball_score(nodes, tets, my_ball);
            let (worst_before, sum_before) = score(nodes);
            if worst_before >= below {
                continue;
            }
            // average of the "ideal" positions: for each tet, the apex that
            // would make it regular on its opposite face
            let mut c = [0.0; 3];
            let mut k = 0.0;
            for &t in my_ball {
                let Some(ideal) = ideal_apex(nodes, tets[t as usize], v as u32) else {
                    continue;
                };
                c = [c[0] + ideal[0], c[1] + ideal[1], c[2] + ideal[2]];
                k += 1.0;
            }
            if k == 0.0 {
                continue;
            }
            let target = c.map(|x| x / k);
            let old = nodes[v];
            // try the full step, then half of it
            for step in [1.0, 0.5, 0.25] {
                nodes[v] = [0, 1, 2].map(|i| old[i] + step * (target[i] - old[i]));
                let (worst_after, sum_after) = score(nodes);
                // better worst element, or the same worst and a better average
                if worst_after > worst_before + 1e-12
                    || (worst_after >= worst_before && sum_after > sum_before + 1e-9)
                {
                    moved += 1;
                    break;
                }
                nodes[v] = old;
            }
        }
        accepted += moved;
        if moved == 0 {
            break;
        }
    }
    accepted
}

/// Sliver repair: for each tetrahedron with γ below `threshold`, each of its free
/// nodes tries a few moves that raise it off its opposite face (and a few in the
/// coordinate directions); the best move is kept when it raises the worst γ of
/// the node's ball without lowering the ball's mean γ. Returns the number of
/// accepted moves.
pub fn repair_slivers(
    nodes: &mut [Point],
    tets: &[[u32; 4]],
    first_free: usize,
    threshold: f64,
    passes: usize,
) -> usize {
    let ball = node_balls(tets, nodes.len());
    let quality = |nodes: &[Point], ti: u32| quality(nodes, tets[ti as usize]);
    let score = |nodes: &[Point], v: usize| ball_score(nodes, tets, &ball[v]);
    let mut accepted = 0;
    for _ in 0..passes {
        let bad: Vec<u32> = (0..tets.len() as u32)
            .filter(|&t| quality(nodes, t) < threshold)
            .collect();
        let mut moved = 0;
        for t in bad {
            let tet = tets[t as usize];
            for (k, &v) in tet.iter().enumerate() {
                let v = v as usize;
                if v < first_free {
                    continue;
                }
                let face: Vec<Point> = (0..4)
                    .filter(|&j| j != k)
                    .map(|j| nodes[tet[j] as usize])
                    .collect();
                let mut nrm = cross(sub(face[1], face[0]), sub(face[2], face[0]));
                let len = norm(nrm);
                if len == 0.0 {
                    continue;
                }
                if dot(nrm, sub(nodes[v], face[0])) < 0.0 {
                    nrm = nrm.map(|x| -x);
                }
                let nrm = nrm.map(|x| x / len);
                let h = (norm(sub(face[1], face[0]))
                    + norm(sub(face[2], face[1]))
                    + norm(sub(face[0], face[2])))
                    / 3.0;
                let old = nodes[v];
                let (before, sum_before) = score(nodes, v);
                let mut best = (before, old);
                let dirs = [
                    nrm,
                    [1.0, 0.0, 0.0],
                    [-1.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    [0.0, -1.0, 0.0],
                    [0.0, 0.0, 1.0],
                    [0.0, 0.0, -1.0],
                ];
                for d in dirs {
                    for step in [0.05, 0.1, 0.2, 0.35] {
                        nodes[v] = [0, 1, 2].map(|i| old[i] + step * h * d[i]);
                        let (w, sum) = score(nodes, v);
                        // a better worst element without making the ball worse on average
                        if w > best.0 + 1e-12 && sum >= sum_before - 1e-9 {
                            best = (w, nodes[v]);
                        }
                    }
                }
                nodes[v] = best.1;
                if best.0 > before + 1e-12 {
                    moved += 1;
                }
            }
        }
        accepted += moved;
        if moved == 0 {
            break;
        }
    }
    accepted
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::quality::gamma;

    /// An octahedron split into 8 positively oriented tets around a centre node (index 6).
    fn octahedron_around(centre: Point) -> (Vec<Point>, Vec<[u32; 4]>) {
        let nodes = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
            centre,
        ];
        let mut tets = Vec::new();
        for &(a, b) in &[(0u32, 2u32), (2, 1), (1, 3), (3, 0)] {
            for &c in &[4u32, 5] {
                let mut t = [a, b, c, 6];
                let p = t.map(|i| nodes[i as usize]);
                if gamma(p[0], p[1], p[2], p[3]) < 0.0 {
                    t.swap(0, 1);
                }
                tets.push(t);
            }
        }
        (nodes, tets)
    }

    fn worst(nodes: &[Point], tets: &[[u32; 4]]) -> f64 {
        tets.iter()
            .map(|t| {
                gamma(
                    nodes[t[0] as usize],
                    nodes[t[1] as usize],
                    nodes[t[2] as usize],
                    nodes[t[3] as usize],
                )
            })
            .fold(1.0, f64::min)
    }

    #[test]
    fn a_displaced_centre_node_moves_back_and_the_boundary_stays() {
        let (mut nodes, tets) = octahedron_around([0.4, 0.2, -0.1]);
        let before = worst(&nodes, &tets);
        let fixed: Vec<Point> = nodes[..6].to_vec();
        assert!(smooth_interior(&mut nodes, &tets, 6, 20, 2.0) > 0);
        assert!(
            worst(&nodes, &tets) > before + 0.1,
            "{before} -> {}",
            worst(&nodes, &tets)
        );
        assert_eq!(&nodes[..6], &fixed[..]);
        let c = nodes[6];
        assert!(c.iter().all(|x| x.abs() < 0.05), "{c:?}");
    }

    #[test]
    fn a_flattened_tet_is_lifted_off_its_face() {
        // the centre pushed almost onto a face plane makes slivers
        let (mut nodes, tets) = octahedron_around([0.3, 0.3, 0.38]);
        let before = worst(&nodes, &tets);
        assert!(before < 0.2, "{before}");
        assert!(repair_slivers(&mut nodes, &tets, 6, 0.5, 10) > 0);
        assert!(
            worst(&nodes, &tets) > before + 0.2,
            "{before} -> {}",
            worst(&nodes, &tets)
        );
    }
}
