//! The execution order of a system's components from its connections (a graph of
//! [`Edge`]s; crate::system builds them from its links).
//!
//! Rule ([`order`]): strongly connected groups of components run in topological
//! order of the connection graph; inside a group (a feedback loop) the order follows the
//! connections depth-first from the component listed first in the .ssd, so the loop
//! structure -> controller -> plant runs in that order and the plant's outputs reach the
//! structure one step later (explicit coupling). A connection whose source output declares
//! direct feedthrough (ModelStructure/Outputs lists an input among its `dependencies`) must
//! run forward; a loop made only of such connections is an algebraic loop this fixed-step
//! master cannot order, and is refused. Outputs without a `dependencies` attribute are taken
//! as computed by fmi2DoStep (no direct feedthrough at a communication point): the master
//! always sets inputs, steps, then reads outputs.

use std::collections::HashMap;

/// A connection as the order sees it: from component `from` to component `to` (indices into
/// the names), `direct` when its source output has direct feedthrough from an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    pub from: usize,
    pub to: usize,
    pub direct: bool,
}

/// The components of a loop of direct-feedthrough connections, which no fixed-step order
/// can serve; the message says how to break it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct AlgebraicLoop {
    pub components: Vec<String>,
    pub message: String,
}

/// The execution order of the components `names` (see the module doc); an error names the
/// components of an algebraic loop.
pub fn order(names: &[&str], links: &[Edge]) -> Result<Vec<usize>, AlgebraicLoop> {
    let n = names.len();
    let mut succ: Vec<Vec<usize>> = vec![Vec::new(); n];
    for l in links {
        if l.from != l.to && !succ[l.from].contains(&l.to) {
            succ[l.from].push(l.to);
        }
    }
    for s in &mut succ {
        s.sort_unstable();
    }
    let scc = tarjan(n, &succ);
    // Topological order of the groups, lowest first-listed member first among the ready ones.
    let groups = scc.iter().copied().max().map_or(0, |m| m + 1);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); groups];
    for (i, &g) in scc.iter().enumerate() {
        members[g].push(i);
    }
    let mut indeg = vec![0usize; groups];
    let mut gsucc: Vec<Vec<usize>> = vec![Vec::new(); groups];
    for (i, s) in succ.iter().enumerate() {
        for &j in s {
            let (a, b) = (scc[i], scc[j]);
            if a != b && !gsucc[a].contains(&b) {
                gsucc[a].push(b);
                indeg[b] += 1;
            }
        }
    }
    let mut ready: Vec<usize> = (0..groups).filter(|&g| indeg[g] == 0).collect();
    let mut result = Vec::with_capacity(n);
    while !ready.is_empty() {
        ready.sort_by_key(|&g| std::cmp::Reverse(members[g][0]));
        let g = ready.pop().unwrap_or_default();
        result.extend(order_group(&members[g], &succ, links, names)?);
        for &h in &gsucc[g] {
            indeg[h] -= 1;
            if indeg[h] == 0 {
                ready.push(h);
            }
        }
    }
    Ok(result)
}

/// Order one strongly connected group: depth-first preorder from its first-listed member,
/// then a stable topological sort of its direct-feedthrough connections.
fn order_group(
    members: &[usize],
    succ: &[Vec<usize>],
    links: &[Edge],
    names: &[&str],
) -> Result<Vec<usize>, AlgebraicLoop> {
    if members.len() == 1 {
        let i = members[0];
        if links.iter().any(|l| l.from == i && l.to == i && l.direct) {
            return Err(AlgebraicLoop {
                components: vec![names[i].to_string()],
                message: format!(
                    "algebraic loop: {} feeds its own direct-feedthrough output back to an input; the fixed-step master cannot order it (break the loop with an FMU without direct feedthrough)",
                    names[i]
                ),
            });
        }
        return Ok(vec![i]);
    }
    let mut pre: Vec<usize> = Vec::new();
    let mut stack = vec![members[0]];
    while let Some(i) = stack.pop() {
        if pre.contains(&i) {
            continue;
        }
        pre.push(i);
        for &j in succ[i].iter().rev() {
            if members.contains(&j) && !pre.contains(&j) {
                stack.push(j);
            }
        }
    }
    let direct: Vec<(usize, usize)> = links
        .iter()
        .filter(|l| l.direct && members.contains(&l.from) && members.contains(&l.to))
        .map(|l| (l.from, l.to))
        .collect();
    let mut indeg: HashMap<usize, usize> = members.iter().map(|&m| (m, 0)).collect();
    for &(_, b) in &direct {
        *indeg.get_mut(&b).unwrap_or(&mut 0) += 1;
    }
    let mut done = Vec::new();
    let mut left: Vec<usize> = pre.clone();
    while !left.is_empty() {
        let Some(pos) = left.iter().position(|m| indeg[m] == 0) else {
            let names: Vec<&str> = left.iter().map(|&i| names[i]).collect();
            return Err(AlgebraicLoop {
                components: names.iter().map(|n| n.to_string()).collect(),
                message: format!(
                    "algebraic loop among {}: every connection around it comes from an output with direct feedthrough (ModelStructure dependencies); the fixed-step master cannot order it (break the loop with an FMU without direct feedthrough)",
                    names.join(", ")
                ),
            });
        };
        let m = left.remove(pos);
        for &(a, b) in &direct {
            if a == m {
                if let Some(d) = indeg.get_mut(&b) {
                    *d -= 1;
                }
            }
        }
        done.push(m);
    }
    Ok(done)
}

/// Strongly connected components (Tarjan); returns the group number of each node.
fn tarjan(n: usize, succ: &[Vec<usize>]) -> Vec<usize> {
    struct St<'a> {
        succ: &'a [Vec<usize>],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        group: Vec<usize>,
        groups: usize,
    }
    fn visit(s: &mut St, v: usize) {
        s.index[v] = Some(s.next);
        s.low[v] = s.next;
        s.next += 1;
        s.stack.push(v);
        s.on[v] = true;
        for k in 0..s.succ[v].len() {
            let w = s.succ[v][k];
            match s.index[w] {
                None => {
                    visit(s, w);
                    s.low[v] = s.low[v].min(s.low[w]);
                }
                Some(iw) if s.on[w] => s.low[v] = s.low[v].min(iw),
                _ => {}
            }
        }
        if Some(s.low[v]) == s.index[v] {
            while let Some(w) = s.stack.pop() {
                s.on[w] = false;
                s.group[w] = s.groups;
                if w == v {
                    break;
                }
            }
            s.groups += 1;
        }
    }
    let mut s = St {
        succ,
        index: vec![None; n],
        low: vec![0; n],
        on: vec![false; n],
        stack: vec![],
        next: 0,
        group: vec![0; n],
        groups: 0,
    };
    for v in 0..n {
        if s.index[v].is_none() {
            visit(&mut s, v);
        }
    }
    s.group
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(from: usize, to: usize, direct: bool) -> Edge {
        Edge { from, to, direct }
    }

    #[test]
    fn orders_the_rths_loop_along_the_connections() {
        // listed: structure, reference, plant, controller; loop s -> c -> p -> s, p -> c
        let names = ["structure", "reference", "plant", "controller"];
        let links = [
            link(0, 3, false),
            link(3, 2, false),
            link(2, 0, false),
            link(2, 3, false),
        ];
        let o = order(&names, &links).unwrap();
        let got: Vec<&str> = o.iter().map(|&i| names[i]).collect();
        assert_eq!(got, ["structure", "controller", "plant", "reference"]);
    }

    #[test]
    fn a_separate_tracker_runs_after_the_plant_that_films_for_it() {
        // systems/vmarths_virtual_camera_fmi3.ssd: s -> c -> p -> s, p -> c, p -> t (the
        // frame), t -> c (the tracked motion), t -> p (the next readout window)
        let names = ["structure", "controller", "plant", "tracker", "reference"];
        let links = [
            link(0, 1, false),
            link(1, 2, false),
            link(2, 1, false),
            link(2, 0, false),
            link(2, 3, false),
            link(3, 1, false),
            link(3, 2, false),
        ];
        let o = order(&names, &links).unwrap();
        let got: Vec<&str> = o.iter().map(|&i| names[i]).collect();
        assert_eq!(
            got,
            ["structure", "controller", "plant", "tracker", "reference"]
        );
    }

    #[test]
    fn feeds_forward_chains_in_topological_order() {
        let names = ["c", "b", "a"];
        let links = [link(2, 1, false), link(1, 0, false)];
        assert_eq!(order(&names, &links).unwrap(), vec![2, 1, 0]);
    }

    #[test]
    fn direct_feedthrough_runs_forward_and_a_direct_loop_is_refused() {
        // loop a -> b -> a; b -> a is direct, so b must run before a
        let names = ["a", "b"];
        assert_eq!(
            order(&names, &[link(0, 1, false), link(1, 0, true)]).unwrap(),
            vec![1, 0]
        );
        let e = order(&names, &[link(0, 1, true), link(1, 0, true)]).unwrap_err();
        assert!(e.message.contains("algebraic loop among a, b"), "{e}");
        assert_eq!(e.components, ["a", "b"]);
        assert!(order(&["x"], &[link(0, 0, true)])
            .unwrap_err()
            .message
            .contains("algebraic loop"));
    }
}
