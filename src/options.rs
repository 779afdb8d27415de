//! The option table (`Mesh.*`, `Geometry.*`, `General.*`): the options harmesh
//! knows, their defaults, Gmsh's legacy aliases, and the Gmsh options that are
//! accepted for compatibility but have no effect here.

use indexmap::IndexMap;

#[derive(Debug, Clone, PartialEq)]
pub enum OptValue {
    Num(f64),
    Str(String),
}

/// What harmesh does with an option.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Used by harmesh.
    Used,
    /// Accepted so that Gmsh scripts run, recorded, but harmesh ignores it
    /// (warned about once).
    Ignored,
}

struct OptionDef {
    name: &'static str,
    default: OptDefault,
    effect: Effect,
    help: &'static str,
}

enum OptDefault {
    Num(f64),
    Str(&'static str),
}

const fn num(name: &'static str, v: f64, effect: Effect, help: &'static str) -> OptionDef {
    OptionDef {
        name,
        default: OptDefault::Num(v),
        effect,
        help,
    }
}

use Effect::{Ignored, Used};

/// Every option harmesh accepts. Gmsh's defaults where Gmsh has the option.
const OPTIONS: &[OptionDef] = &[
    num(
        "Mesh.MeshSizeFactor",
        1.0,
        Used,
        "factor applied to all mesh sizes",
    ),
    num("Mesh.MeshSizeMin", 0.0, Used, "minimum mesh size"),
    num("Mesh.MeshSizeMax", 1e22, Used, "maximum mesh size"),
    num(
        "Mesh.MeshSizeFromCurvature",
        0.0,
        Ignored,
        "elements per 2*Pi radians of curvature",
    ),
    num(
        "Mesh.MeshSizeFromPoints",
        1.0,
        Ignored,
        "sizes from geometry points",
    ),
    num(
        "Mesh.MeshSizeExtendFromBoundary",
        1.0,
        Ignored,
        "extend sizes from the boundary",
    ),
    num(
        "Mesh.MeshSizeFromParametricPoints",
        0.0,
        Ignored,
        "sizes from parametric points",
    ),
    num(
        "Mesh.Algorithm",
        6.0,
        Ignored,
        "2-D algorithm (harmesh has one)",
    ),
    num(
        "Mesh.Algorithm3D",
        1.0,
        Ignored,
        "3-D algorithm (harmesh uses TetGen)",
    ),
    num(
        "Mesh.RemeshAlgorithm",
        1.0,
        Ignored,
        "Gmsh 2.x compound splitting (harmesh always splits automatically)",
    ),
    num(
        "Mesh.RemeshParametrization",
        0.0,
        Ignored,
        "Gmsh 2.x compound parametrization (harmesh uses the harmonic map)",
    ),
    num(
        "Mesh.LcIntegrationPrecision",
        1e-9,
        Ignored,
        "accuracy of 1-D size integration",
    ),
    num(
        "Mesh.MinimumCirclePoints",
        7.0,
        Ignored,
        "points per circle",
    ),
    num(
        "Mesh.MinimumCurvePoints",
        3.0,
        Used,
        "minimum points on a closed curve",
    ),
    num("Mesh.Optimize", 1.0, Used, "optimise the tetrahedral mesh"),
    num("Mesh.OptimizeNetgen", 0.0, Ignored, "Netgen optimiser"),
    num(
        "Mesh.ElementOrder",
        1.0,
        Used,
        "element order (harmesh writes order 1)",
    ),
    num(
        "Mesh.SaveAll",
        0.0,
        Used,
        "save all elements, not only those in physical groups",
    ),
    num(
        "Mesh.MshFileVersion",
        4.1,
        Used,
        "MSH version written: 4.1 or 2.2",
    ),
    num(
        "Mesh.Binary",
        0.0,
        Ignored,
        "binary MSH (harmesh writes ASCII)",
    ),
    num(
        "Mesh.Smoothing",
        1.0,
        Used,
        "smoothing steps of the surface mesh",
    ),
    num("Mesh.RecombineAll", 0.0, Ignored, "quadrangles"),
    num(
        "Mesh.SmoothCrossField",
        0.0,
        Ignored,
        "cross-field smoothing for quadrangles",
    ),
    num(
        "Mesh.ScalingFactor",
        1.0,
        Used,
        "scale node coordinates on output",
    ),
    num("Mesh.RandomSeed", 1.0, Ignored, "random seed"),
    num("Mesh.Dimension", 3.0, Ignored, "dimension in the GUI"),
    num(
        "Mesh.AngleToleranceFacetOverlap",
        0.1,
        Ignored,
        "facet overlap tolerance",
    ),
    num(
        "Mesh.StlRemoveDuplicateTriangles",
        0.0,
        Used,
        "remove duplicate triangles when reading STL",
    ),
    // harmesh's own options
    num(
        "Mesh.RemeshChordalError",
        0.1,
        Used,
        "largest chordal deviation from the input, as a fraction of the mesh size; the size is reduced where the surface is curved (down to a quarter); 0 disables (harmesh)",
    ),
    num(
        "Mesh.RemeshThicknessFactor",
        1.0,
        Used,
        "the size is at most this times the local thickness of a wall thinner than the mesh size (down to a quarter of it), so triangles follow both of its faces; 0 disables (harmesh)",
    ),
    num(
        "Mesh.RemeshFidelityPasses",
        3.0,
        Used,
        "at most this many meshes of a compound after the first, each made where the one before failed: with a smaller size (down to an eighth) where the input stands off it by more than min(size/2, 0.5 % of the diagonal), but not below size/5, and the size bounded by the thickness of the thin walls where it crossed itself, lost the input's topology or folded to a knife edge; the best mesh is kept; each costs about one remeshing; 0 keeps the first (harmesh)",
    ),
    num(
        "Mesh.RemeshFeatureAngle",
        60.0,
        Used,
        "dihedral angle (degrees) above which an input edge is kept as a feature line when remeshing; 0 keeps none (harmesh)",
    ),
    num(
        "Mesh.RemeshMaxAspectRatio",
        4.0,
        Used,
        "largest chart aspect ratio H/D before it is split (harmesh)",
    ),
    num(
        "Mesh.RemeshMaxTriangles",
        5e6,
        Used,
        "refuse a surface remesh estimated above this many triangles (area over the local size squared) before meshing (harmesh)",
    ),
    num(
        "Mesh.MaxTetrahedra",
        5e7,
        Used,
        "refuse a volume mesh estimated above this many tetrahedra before meshing (harmesh)",
    ),
    num(
        "Mesh.RemeshFillHoles",
        -1.0,
        Used,
        "fill the holes of a compound whose cap stays within the Hausdorff target of its loop: -1 when every boundary loop is such a hole (a closed surface with defects), 1 those holes whatever the other loops, 0 none (harmesh)",
    ),
    num(
        "Mesh.RepairNonManifold",
        1.0,
        Used,
        "repair non-manifold edges on Merge: surfaces touching along them are parted (nothing dropped); elsewhere the triangles that continue the surface least are dropped; 0 keeps them, and a compound over them is refused (harmesh)",
    ),
    num(
        "Geometry.Tolerance",
        1e-8,
        Used,
        "weld tolerance, relative to the bounding-box diagonal",
    ),
    num(
        "Geometry.HideCompounds",
        1.0,
        Ignored,
        "show compound members in the GUI",
    ),
    num(
        "Geometry.AutoCoherence",
        1.0,
        Ignored,
        "merge duplicate geometry",
    ),
    num(
        "Geometry.MinComponentTriangles",
        0.0,
        Used,
        "drop connected components with fewer triangles (harmesh)",
    ),
    num("General.Terminal", 1.0, Ignored, "print to the terminal"),
    num(
        "General.Verbosity",
        5.0,
        Used,
        "0 silent, 1 errors, 2 warnings, 3 direct, 4 information, 5 status, 99 debug",
    ),
    num("General.NumThreads", 0.0, Used, "threads (0: all cores)"),
    num("General.ExpertMode", 0.0, Ignored, "expert mode"),
    OptionDef {
        name: "General.TetgenPath",
        default: OptDefault::Str("tetgen"),
        effect: Used,
        help: "the tetgen executable (harmesh; also env HARMESH_TETGEN)",
    },
];

/// Gmsh's old names for mesh-size options.
const ALIASES: &[(&str, &str)] = &[
    ("Mesh.CharacteristicLengthFactor", "Mesh.MeshSizeFactor"),
    ("Mesh.CharacteristicLengthMin", "Mesh.MeshSizeMin"),
    ("Mesh.CharacteristicLengthMax", "Mesh.MeshSizeMax"),
    (
        "Mesh.CharacteristicLengthFromCurvature",
        "Mesh.MeshSizeFromCurvature",
    ),
    (
        "Mesh.CharacteristicLengthFromPoints",
        "Mesh.MeshSizeFromPoints",
    ),
    (
        "Mesh.CharacteristicLengthExtendFromBoundary",
        "Mesh.MeshSizeExtendFromBoundary",
    ),
    (
        "Mesh.CharacteristicLengthFromParametricPoints",
        "Mesh.MeshSizeFromParametricPoints",
    ),
];

#[derive(Debug, Clone)]
pub struct Options {
    values: IndexMap<&'static str, OptValue>,
}

impl Default for Options {
    fn default() -> Self {
        let values = OPTIONS
            .iter()
            .map(|d| {
                let v = match d.default {
                    OptDefault::Num(x) => OptValue::Num(x),
                    OptDefault::Str(s) => OptValue::Str(s.to_string()),
                };
                (d.name, v)
            })
            .collect();
        Options { values }
    }
}

/// Resolve a user-written option name (with Gmsh's aliases) to its canonical definition.
fn lookup(name: &str) -> Option<&'static OptionDef> {
    let canonical = ALIASES
        .iter()
        .find(|(alias, _)| *alias == name)
        .map(|(_, c)| *c)
        .unwrap_or(name);
    OPTIONS.iter().find(|d| d.name == canonical)
}

/// Options whose names are close to `name` (for "did you mean" hints).
pub fn suggestions(name: &str) -> Vec<&'static str> {
    let (cat, key) = name.split_once('.').unwrap_or(("", name));
    let key_l = key.to_lowercase();
    let mut out: Vec<&'static str> = OPTIONS
        .iter()
        .map(|d| d.name)
        .chain(ALIASES.iter().map(|(a, _)| *a))
        .filter(|n| {
            let (c, k) = n.split_once('.').unwrap();
            let k = k.to_lowercase();
            c == cat && (k.contains(&key_l) || key_l.contains(&k) || edit_distance(&k, &key_l) <= 3)
        })
        .collect();
    out.dedup();
    out.truncate(3);
    out
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
        }
        prev = cur;
    }
    prev[b.len()]
}

#[derive(Debug)]
pub enum OptionError {
    Unknown,
    WrongType {
        expected: &'static str,
    },
    /// A value of the right type that the option cannot take (the reason).
    BadValue(String),
}

/// The values a numeric option can take, where it has a constraint.
fn check_value(name: &str, x: f64) -> Result<(), String> {
    if !x.is_finite() && name != "Mesh.MeshSizeMax" {
        return Err(format!("{name} must be a finite number, not {x}"));
    }
    match name {
        "Mesh.MshFileVersion" if ![2.0, 2.2, 4.0, 4.1].contains(&x) => Err(format!(
            "Mesh.MshFileVersion {x}: harmesh writes MSH 2.2 and 4.1 (2, 2.2, 4 or 4.1)"
        )),
        "Mesh.MeshSizeFactor" | "Mesh.MeshSizeMax" if x.is_nan() || x <= 0.0 => {
            Err(format!("{name} must be positive, not {x}"))
        }
        "Mesh.MeshSizeMin" if x < 0.0 => Err(format!("{name} must be 0 or more, not {x}")),
        _ => Ok(()),
    }
}

impl Options {
    /// Set an option by its user-facing name. Returns the option's effect so the
    /// caller can warn about options that do nothing here.
    pub fn set(&mut self, name: &str, value: OptValue) -> Result<Effect, OptionError> {
        let def = lookup(name).ok_or(OptionError::Unknown)?;
        let slot = self
            .values
            .get_mut(def.name)
            .expect("every definition has a value");
        match (&*slot, &value) {
            (OptValue::Num(_), OptValue::Num(x)) => {
                check_value(def.name, *x).map_err(OptionError::BadValue)?
            }
            (OptValue::Str(_), OptValue::Str(_)) => {}
            (OptValue::Num(_), _) => {
                return Err(OptionError::WrongType {
                    expected: "a number",
                })
            }
            (OptValue::Str(_), _) => {
                return Err(OptionError::WrongType {
                    expected: "a string",
                })
            }
        }
        *slot = value;
        Ok(def.effect)
    }

    pub fn get(&self, name: &str) -> Option<&OptValue> {
        lookup(name).and_then(|d| self.values.get(d.name))
    }

    /// A numeric option by canonical or alias name. Panics on a name that is not
    /// in the table: callers inside harmesh use fixed, known names.
    pub fn num(&self, name: &str) -> f64 {
        match self.get(name) {
            Some(OptValue::Num(x)) => *x,
            _ => panic!("option {name} is not a numeric option of harmesh"),
        }
    }

    pub fn string(&self, name: &str) -> String {
        match self.get(name) {
            Some(OptValue::Str(s)) => s.clone(),
            _ => panic!("option {name} is not a string option of harmesh"),
        }
    }

    /// One line per known option, for `harmesh --list-options`.
    pub fn describe_all() -> String {
        let mut s = String::new();
        for d in OPTIONS {
            let default = match d.default {
                OptDefault::Num(x) => format!("{x}"),
                OptDefault::Str(v) => format!("\"{v}\""),
            };
            let note = if d.effect == Ignored {
                " [accepted for Gmsh compatibility, no effect]"
            } else {
                ""
            };
            s.push_str(&format!(
                "{:<40} {:>10}  {}{}\n",
                d.name, default, d.help, note
            ));
        }
        for (a, c) in ALIASES {
            if a != c {
                s.push_str(&format!("{a:<40} alias of {c}\n"));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legacy_alias_sets_the_canonical_option() {
        let mut o = Options::default();
        o.set("Mesh.CharacteristicLengthFactor", OptValue::Num(0.1))
            .unwrap();
        assert_eq!(o.num("Mesh.MeshSizeFactor"), 0.1);
        assert_eq!(o.num("Mesh.CharacteristicLengthFactor"), 0.1);
    }

    #[test]
    fn unknown_option_is_an_error_with_suggestions() {
        let mut o = Options::default();
        assert!(matches!(
            o.set("Mesh.MeshSizeFactr", OptValue::Num(1.0)),
            Err(OptionError::Unknown)
        ));
        assert!(suggestions("Mesh.MeshSizeFactr").contains(&"Mesh.MeshSizeFactor"));
    }

    #[test]
    fn wrong_type_is_rejected() {
        let mut o = Options::default();
        assert!(o
            .set("Mesh.MeshSizeFactor", OptValue::Str("x".into()))
            .is_err());
    }

    #[test]
    fn ignored_options_report_their_effect() {
        let mut o = Options::default();
        assert_eq!(
            o.set("Mesh.RemeshAlgorithm", OptValue::Num(1.0)).unwrap(),
            Effect::Ignored
        );
        assert_eq!(
            o.set("Mesh.MeshSizeMax", OptValue::Num(1.0)).unwrap(),
            Effect::Used
        );
    }
}
