//! Compiling a [`ModelSpec`] into a [`Model`]: validation (every error names
//! the field, `bodies[3].inertia: …`), name resolution, the topological
//! order of the tree, the elements (each validated by its own module in
//! [`crate::elements`]), the preloads, the per-model constants of the
//! recursions (`Tree`) and a kinematics pass at the design position for
//! the defaults that depend on it (spring reference lengths).

use std::collections::HashMap;

use super::{Attach, Body, Dof, Joint, Marker, Model, NONE, Tree};
use crate::dynamics::spatial::{M3, V3, bryant};
use crate::elements::{Element, ElementKind};
use crate::error::{MbsError, Result, invalid};
use crate::spec::{CoordinateRef, GROUND, MarkerRef, MarkerSpec, ModelSpec};
use crate::table::Law;

fn v3(a: &[f64; 3]) -> V3 {
    V3::new(a[0], a[1], a[2])
}

pub(crate) fn check_finite(path: &str, v: &[f64]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(invalid(path, "must be finite"))
    }
}

fn marker_from(path: &str, m: &MarkerSpec) -> Result<Marker> {
    check_finite(&format!("{path}.position"), &m.position)?;
    check_finite(&format!("{path}.rotation"), &m.rotation)?;
    Ok(Marker {
        name: m.name.clone(),
        pos: v3(&m.position),
        rot: bryant(&m.rotation),
    })
}

/// Checks an inertia tensor: symmetric, positive definite, triangle inequality.
fn check_inertia(path: &str, i: &M3) -> Result<()> {
    let scale = i.abs().max().max(f64::MIN_POSITIVE);
    // Symmetry to 1e-9 relative: inputs are typed-in numbers, asymmetry means a typo.
    if (i - i.transpose()).abs().max() > 1e-9 * scale {
        return Err(invalid(path, "not symmetric"));
    }
    // Principal moments by nalgebra's fixed-size 3×3 solver rather than faer:
    // measured (benches/inertia_eigen.rs, same run) 0.37 µs median against
    // faer's 1.75 µs (dynamic size, heap workspace), 4.7× slower, for the same
    // moments.
    let eig = nalgebra::SymmetricEigen::new(*i).eigenvalues;
    let mut e = [eig[0], eig[1], eig[2]];
    e.sort_by(f64::total_cmp);
    if e[0] <= 0.0 {
        return Err(invalid(
            path,
            format!("not positive definite (principal moments {e:?})"),
        ));
    }
    // Triangle inequality I3 ≤ I1 + I2 (equality for a thin plate), 1e-9 relative slack.
    if e[2] > (e[0] + e[1]) * (1.0 + 1e-9) {
        return Err(invalid(
            path,
            format!("principal moments {e:?} violate the triangle inequality I3 ≤ I1 + I2"),
        ));
    }
    Ok(())
}

/// A marker's position and frame on `body` (NONE: the ground); `None` is
/// the body frame.
fn find_marker(
    ground_markers: &[Marker],
    bodies: &[Body],
    path: &str,
    body: usize,
    marker: &Option<String>,
) -> Result<(V3, M3)> {
    let list = if body == NONE {
        ground_markers
    } else {
        &bodies[body].markers
    };
    match marker {
        None => Ok((V3::zeros(), M3::identity())),
        Some(name) => list
            .iter()
            .find(|m| &m.name == name)
            .map(|m| (m.pos, m.rot))
            .ok_or_else(|| MbsError::UnknownName {
                path: path.into(),
                kind: "marker".into(),
                name: name.clone(),
            }),
    }
}

/// Resolves the names an element refers to (markers, coordinates) in the
/// bodies and joints compiled so far.
pub(crate) struct Resolver<'a> {
    ground_markers: &'a [Marker],
    bodies: &'a [Body],
    joints: &'a [Joint],
    body_index: &'a HashMap<String, usize>,
}

impl Resolver<'_> {
    /// The attachment of a marker (or a body frame) named by `r`.
    pub(crate) fn attach(&self, path: &str, r: &MarkerRef) -> Result<Attach> {
        let body = if r.body == GROUND {
            NONE
        } else {
            *self
                .body_index
                .get(&r.body)
                .ok_or_else(|| MbsError::UnknownName {
                    path: format!("{path}.body"),
                    kind: "body".into(),
                    name: r.body.clone(),
                })?
        };
        let (pos, rot) = find_marker(
            self.ground_markers,
            self.bodies,
            &format!("{path}.marker"),
            body,
            &r.marker,
        )?;
        Ok(Attach {
            body,
            pos,
            rot,
            rot_identity: rot == M3::identity(),
        })
    }

    /// The index in q of a joint coordinate.
    pub(crate) fn coordinate(&self, path: &str, c: &CoordinateRef) -> Result<usize> {
        let joint = self
            .joints
            .iter()
            .find(|j| j.name == c.joint)
            .ok_or_else(|| MbsError::UnknownName {
                path: format!("{path}.joint"),
                kind: "joint".into(),
                name: c.joint.clone(),
            })?;
        if c.index >= joint.ndof {
            return Err(invalid(
                format!("{path}.index"),
                format!(
                    "joint `{}` has {} coordinates, index {} is out of range",
                    joint.name, joint.ndof, c.index
                ),
            ));
        }
        Ok(joint.dof_start + c.index)
    }
}

/// A validated, prepared copy of a law.
pub(crate) fn law(path: String, l: &Law) -> Result<Law> {
    let mut l = l.clone();
    l.prepare().map_err(|m| invalid(path, m))?;
    Ok(l)
}

/// A finite, non-negative number.
pub(crate) fn nonneg(path: String, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(path, format!("must be finite and ≥ 0, got {v}")))
    }
}

/// Validates a description and builds the model: [`validate`] (names,
/// masses, inertias, the joint tree), [`lower`] (topological order, bodies,
/// joints, coordinates, elements with their internal states, preloads) and
/// [`at_design_position`] (the defaults that need the kinematics at q0).
pub(crate) fn compile(spec: ModelSpec) -> Result<Model> {
    let tree = validate(&spec)?;
    let mut model = lower(spec, &tree)?;
    at_design_position(&mut model);
    Ok(model)
}

/// What validation learns of the joint tree: the joint of every body (spec
/// order) and the topological order of the bodies.
pub(crate) struct TreeOrder {
    joint_of_child: Vec<usize>,
    order: Vec<usize>,
}

/// Checks every body, joint and their tree (element descriptions are
/// checked by their modules while lowering).
pub(crate) fn validate(spec: &ModelSpec) -> Result<TreeOrder> {
    check_finite("gravity", &spec.gravity)?;
    let body_index = validate_bodies(spec)?;
    let joint_of_child = validate_joints(spec, &body_index)?;
    let order = topological_order(spec, &joint_of_child)?;
    Ok(TreeOrder {
        joint_of_child,
        order,
    })
}

/// Names, masses, centres of mass, inertias and marker names of the bodies;
/// returns the spec index of every body name.
fn validate_bodies(spec: &ModelSpec) -> Result<HashMap<&str, usize>> {
    let mut body_index: HashMap<&str, usize> = HashMap::new();
    for (i, b) in spec.bodies.iter().enumerate() {
        let path = format!("bodies[{i}]");
        if b.name == GROUND {
            return Err(invalid(
                format!("{path}.name"),
                "`ground` is reserved for the fixed ground",
            ));
        }
        if body_index.insert(b.name.as_str(), i).is_some() {
            return Err(invalid(
                format!("{path}.name"),
                format!("duplicate body name `{}`", b.name),
            ));
        }
        if !(b.mass.is_finite() && b.mass > 0.0) {
            return Err(invalid(
                format!("{path}.mass"),
                format!("must be positive, got {}", b.mass),
            ));
        }
        check_finite(&format!("{path}.com"), &b.com)?;
        let flat: Vec<f64> = b.inertia.iter().flatten().copied().collect();
        check_finite(&format!("{path}.inertia"), &flat)?;
        check_inertia(&format!("{path}.inertia"), &M3::from_row_slice(&flat))?;
        let mut seen = HashMap::new();
        for (k, m) in b.markers.iter().enumerate() {
            if seen.insert(m.name.as_str(), k).is_some() {
                return Err(invalid(
                    format!("{path}.markers[{k}].name"),
                    format!("duplicate marker name `{}`", m.name),
                ));
            }
        }
    }
    Ok(body_index)
}

/// One joint per body, names known, initial values of the right length;
/// returns the joint of every body (spec order).
fn validate_joints(spec: &ModelSpec, body_index: &HashMap<&str, usize>) -> Result<Vec<usize>> {
    let mut joint_of_child: Vec<Option<usize>> = vec![None; spec.bodies.len()];
    let mut joint_names = HashMap::new();
    for (j, js) in spec.joints.iter().enumerate() {
        let path = format!("joints[{j}]");
        if joint_names.insert(js.name.as_str(), j).is_some() {
            return Err(invalid(
                format!("{path}.name"),
                format!("duplicate joint name `{}`", js.name),
            ));
        }
        if js.child == GROUND {
            return Err(invalid(
                format!("{path}.child"),
                "the ground cannot be a child",
            ));
        }
        let c = *body_index
            .get(js.child.as_str())
            .ok_or_else(|| MbsError::UnknownName {
                path: format!("{path}.child"),
                kind: "body".into(),
                name: js.child.clone(),
            })?;
        if js.parent != GROUND && !body_index.contains_key(js.parent.as_str()) {
            return Err(MbsError::UnknownName {
                path: format!("{path}.parent"),
                kind: "body".into(),
                name: js.parent.clone(),
            });
        }
        if let Some(other) = joint_of_child[c] {
            return Err(MbsError::Topology {
                message: format!(
                    "body `{}` is the child of joints `{}` and `{}`: the joints must form a tree; close loops with a bushing element",
                    js.child, spec.joints[other].name, js.name
                ),
            });
        }
        joint_of_child[c] = Some(j);
        let n = js.kind.dof();
        for (field, v) in [("q0", &js.q0), ("v0", &js.v0)] {
            if !v.is_empty() && v.len() != n {
                return Err(invalid(
                    format!("{path}.{field}"),
                    format!("{} has {} coordinates, got {}", js.name, n, v.len()),
                ));
            }
            check_finite(&format!("{path}.{field}"), v)?;
        }
    }
    joint_of_child
        .iter()
        .enumerate()
        .map(|(i, j)| {
            j.ok_or_else(|| MbsError::Topology {
                message: format!(
                    "body `{}` (bodies[{i}]) has no joint; give it one (FIXED for none)",
                    spec.bodies[i].name
                ),
            })
        })
        .collect()
}

/// Topological order from the ground (depth first: every parent before its
/// children); a cycle is an error.
fn topological_order(spec: &ModelSpec, joint_of_child: &[usize]) -> Result<Vec<usize>> {
    let mut order: Vec<usize> = Vec::with_capacity(spec.bodies.len());
    let mut frontier: Vec<&str> = vec![GROUND];
    let mut placed = vec![false; spec.bodies.len()];
    while let Some(parent) = frontier.pop() {
        for (i, _) in spec.bodies.iter().enumerate() {
            if !placed[i] && spec.joints[joint_of_child[i]].parent == parent {
                placed[i] = true;
                order.push(i);
                frontier.push(spec.bodies[i].name.as_str());
            }
        }
    }
    if order.len() != spec.bodies.len() {
        let stuck: Vec<&str> = (0..spec.bodies.len())
            .filter(|&i| !placed[i])
            .map(|i| spec.bodies[i].name.as_str())
            .collect();
        return Err(MbsError::Topology {
            message: format!(
                "cycle in the joint graph through bodies {stuck:?}: the joints must form a tree rooted at the ground; close loops with a bushing element"
            ),
        });
    }
    // A stable order by discovery is already topological.
    Ok(order)
}

/// The joints lowered into coordinates, in body (topological) order.
struct Coordinates {
    joints: Vec<Joint>,
    dofs: Vec<Dof>,
    q0: Vec<f64>,
    v0: Vec<f64>,
    names: Vec<String>,
    /// Last coordinate of the nearest ancestor-or-self joint with freedoms, per body.
    last_dof: Vec<usize>,
}

/// Lowers a validated description into the model (the design-position
/// defaults still open).
fn lower(spec: ModelSpec, tree: &TreeOrder) -> Result<Model> {
    let ground_markers: Vec<Marker> = spec
        .ground_markers
        .iter()
        .enumerate()
        .map(|(k, m)| marker_from(&format!("ground_markers[{k}]"), m))
        .collect::<Result<_>>()?;
    let bodies = lower_bodies(&spec, &tree.order)?;
    let c = lower_joints(&spec, tree, &ground_markers, &bodies)?;
    let body_index = bodies
        .iter()
        .enumerate()
        .map(|(k, b)| (b.name.clone(), k))
        .collect();
    let resolver = Resolver {
        ground_markers: &ground_markers,
        bodies: &bodies,
        joints: &c.joints,
        body_index: &body_index,
    };
    let mut el = lower_elements(&spec, &resolver)?;
    apply_preloads(&spec, &el.names, &mut el.elements)?;
    let tree = Tree::new(&bodies, &c.joints, &c.dofs);
    Ok(Model {
        name: spec.name.clone(),
        gravity: v3(&spec.gravity),
        bodies,
        joints: c.joints,
        dofs: c.dofs,
        elements: el.elements,
        q0: c.q0,
        v0: c.v0,
        z0: vec![0.0; el.n_states],
        coordinate_names: c.names,
        channel_names: el.channel_names,
        tyres: el.tyres,
        body_last_dof: c.last_dof,
        tree,
        spec,
    })
}

/// The bodies in topological order, markers compiled.
fn lower_bodies(spec: &ModelSpec, order: &[usize]) -> Result<Vec<Body>> {
    order
        .iter()
        .map(|&i| {
            let b = &spec.bodies[i];
            let markers = b
                .markers
                .iter()
                .enumerate()
                .map(|(k, m)| marker_from(&format!("bodies[{i}].markers[{k}]"), m))
                .collect::<Result<_>>()?;
            let flat: Vec<f64> = b.inertia.iter().flatten().copied().collect();
            Ok(Body {
                name: b.name.clone(),
                mass: b.mass,
                com: v3(&b.com),
                inertia: M3::from_row_slice(&flat),
                markers,
            })
        })
        .collect()
}

/// The joints with their frames, and the coordinates with their tree
/// parents, names and initial values.
fn lower_joints(
    spec: &ModelSpec,
    tree: &TreeOrder,
    ground_markers: &[Marker],
    bodies: &[Body],
) -> Result<Coordinates> {
    let name_to_new: HashMap<&str, usize> = bodies
        .iter()
        .enumerate()
        .map(|(k, b)| (b.name.as_str(), k))
        .collect();
    let find_marker = |path: &str, body: usize, marker: &Option<String>| {
        find_marker(ground_markers, bodies, path, body, marker)
    };
    let n_bodies = tree.order.len();
    let mut c = Coordinates {
        joints: Vec::with_capacity(n_bodies),
        dofs: Vec::new(),
        q0: Vec::new(),
        v0: Vec::new(),
        names: Vec::new(),
        last_dof: vec![NONE; n_bodies],
    };
    for (k, &i) in tree.order.iter().enumerate() {
        let j = tree.joint_of_child[i];
        let js = &spec.joints[j];
        let path = format!("joints[{j}]");
        let parent = if js.parent == GROUND {
            NONE
        } else {
            name_to_new[js.parent.as_str()]
        };
        let (pos_p, rot_p) =
            find_marker(&format!("{path}.parent_marker"), parent, &js.parent_marker)?;
        let (pos_c, rot_c) = find_marker(&format!("{path}.child_marker"), k, &js.child_marker)?;
        let n = js.kind.dof();
        let dof_start = c.dofs.len();
        let mut prev = if parent == NONE {
            NONE
        } else {
            c.last_dof[parent]
        };
        for (f, suffix) in js.kind.freedoms().iter().zip(js.kind.coordinate_names()) {
            c.dofs.push(Dof {
                body: k,
                freedom: *f,
                parent: prev,
            });
            prev = c.dofs.len() - 1;
            c.names.push(format!("{}.{}", js.name, suffix));
        }
        c.last_dof[k] = prev;
        for (dst, src) in [(&mut c.q0, &js.q0), (&mut c.v0, &js.v0)] {
            if src.is_empty() {
                dst.extend(std::iter::repeat_n(0.0, n));
            } else {
                dst.extend_from_slice(src);
            }
        }
        c.joints.push(Joint {
            name: js.name.clone(),
            kind: js.kind,
            parent,
            rot_p,
            pos_p,
            rot_c,
            pos_c,
            dof_start,
            ndof: n,
        });
    }
    Ok(c)
}

/// The compiled elements with their channels, tyre slots and internal-state
/// slices.
struct Elements {
    elements: Vec<Element>,
    channel_names: Vec<String>,
    tyres: Vec<usize>,
    n_states: usize,
    /// Element index by name.
    names: HashMap<String, usize>,
}

/// Every element validated and compiled by its module.
fn lower_elements(spec: &ModelSpec, resolver: &Resolver) -> Result<Elements> {
    let mut el = Elements {
        elements: Vec::with_capacity(spec.elements.len()),
        channel_names: Vec::new(),
        tyres: Vec::new(),
        n_states: 0,
        names: HashMap::new(),
    };
    for (e, es) in spec.elements.iter().enumerate() {
        let p = format!("elements[{e}]");
        let name = es.name().to_string();
        if el.names.insert(name.clone(), e).is_some() {
            return Err(invalid(
                format!("{p}.name"),
                format!("duplicate element name `{name}`"),
            ));
        }
        let channel = el.channel_names.len();
        let kind = ElementKind::compile(es, &p, resolver, el.tyres.len())?;
        if matches!(kind, ElementKind::Tyre(_)) {
            el.tyres.push(el.elements.len());
        }
        el.channel_names.extend(kind.channel_names(&name));
        let state = el.n_states;
        el.n_states += kind.n_states();
        el.elements.push(Element {
            name,
            kind,
            channel,
            state,
        });
    }
    Ok(el)
}

/// Adds the `preloads` to their bushings and tyres.
fn apply_preloads(
    spec: &ModelSpec,
    element_names: &HashMap<String, usize>,
    elements: &mut [Element],
) -> Result<()> {
    for (i, pl) in spec.preloads.iter().enumerate() {
        let p = format!("preloads[{i}]");
        let e = *element_names
            .get(&pl.element)
            .ok_or_else(|| MbsError::UnknownName {
                path: format!("{p}.element"),
                kind: "element".into(),
                name: pl.element.clone(),
            })?;
        check_finite(&format!("{p}.force"), &pl.force)?;
        check_finite(&format!("{p}.moment"), &pl.moment)?;
        match &mut elements[e].kind {
            ElementKind::Bushing(b) => {
                for (field, v, off) in [("force", &pl.force, 0), ("moment", &pl.moment, 3)] {
                    match v.len() {
                        0 => {}
                        3 => {
                            for k in 0..3 {
                                b.preload[off + k] += v[k];
                            }
                        }
                        n => {
                            return Err(invalid(
                                format!("{p}.{field}"),
                                format!(
                                    "a bushing preload has 3 components (axes of frame a), got {n}"
                                ),
                            ));
                        }
                    }
                }
            }
            ElementKind::Tyre(t) => {
                if !pl.moment.is_empty() {
                    return Err(invalid(
                        format!("{p}.moment"),
                        "a tyre takes no preload moment",
                    ));
                }
                match pl.force.len() {
                    0 => {}
                    1 => t.preload += pl.force[0],
                    n => {
                        return Err(invalid(
                            format!("{p}.force"),
                            format!("a tyre preload is one radial force (N), got {n} components"),
                        ));
                    }
                }
            }
            _ => {
                return Err(invalid(
                    format!("{p}.element"),
                    format!(
                        "`{}` is neither a bushing nor a tyre: only those take preloads",
                        pl.element
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The defaults that depend on the design position (the joints at q0, at
/// rest): spring and Maxwell reference lengths, the initial element states.
fn at_design_position(model: &mut Model) {
    let mut ws = crate::dynamics::Workspace::new(model);
    let zero = vec![0.0; model.q0.len()];
    ws.kinematics(model, &model.q0, &zero);
    let mut z0 = std::mem::take(&mut model.z0);
    for el in &mut model.elements {
        let n = el.kind.n_states();
        el.kind
            .at_design_position(&ws, &mut z0[el.state..el.state + n]);
    }
    model.z0 = z0;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `R diag(d) Rᵀ` for a rotation by Bryant angles: principal moments `d`.
    fn rotated(d: [f64; 3]) -> M3 {
        let r = bryant(&[0.3, -0.7, 1.1]);
        r * M3::from_diagonal(&V3::new(d[0], d[1], d[2])) * r.transpose()
    }

    /// Closed form: the principal moments of a rotated diagonal tensor are its
    /// diagonal. The error message prints them; 1e-12 relative is far above
    /// the eigensolver's error (≈ ε·max moment) and far below the margins of
    /// the cases (0.5 of 3 over the triangle bound, 0.1 below zero).
    #[test]
    fn check_inertia_uses_the_principal_moments_of_a_rotated_tensor() {
        assert!(check_inertia("i", &rotated([2.0, 3.0, 4.0])).is_ok());
        // Thin plate: I3 = I1 + I2 exactly, accepted within the 1e-9 slack.
        assert!(check_inertia("i", &rotated([1.0, 2.0, 3.0])).is_ok());
        let e = check_inertia("i", &rotated([1.0, 2.0, 3.5])).unwrap_err();
        assert!(e.to_string().contains("triangle inequality"), "{e}");
        let e = check_inertia("i", &rotated([-0.1, 2.0, 2.0])).unwrap_err();
        assert!(e.to_string().contains("not positive definite"), "{e}");
        // The moments reported: the smallest first.
        let MbsError::Invalid { message, .. } = e else {
            panic!("{e}")
        };
        let start = message.find('[').expect("moments") + 1;
        let end = message.find(']').expect("moments");
        let got: Vec<f64> = message[start..end]
            .split(',')
            .map(|s| s.trim().parse().expect("a number"))
            .collect();
        for (g, w) in got.iter().zip([-0.1, 2.0, 2.0]) {
            assert!((g - w).abs() < 1e-12 * 2.0, "{got:?}");
        }
    }
}
