//! The statements that define size fields and the entities a field's actions
//! make: `Field[n] = Type;`, `Field[n].Option = value;`, `Field[n].run;`,
//! `Curve Loop(t) = {...};` and `Plane Surface(t) = {...};`.

use std::path::PathBuf;

use super::{check_math_eval, Evaluator, Value};
use crate::diag::{Error, Result, Span};
use crate::fields;
use crate::geo::ast::Expr;
use crate::log;
use crate::model::{Field, FieldValue, PlaneSurface};

impl Evaluator {
    pub(super) fn field_define(&mut self, sp: &Span, id: &Expr, field_type: &str) -> Result<()> {
        let t = self.tag(id)?;
        if fields::options_of(field_type).is_none() {
            let known: Vec<&str> = fields::KNOWN.iter().map(|(k, _)| *k).collect();
            return Err(
                Error::script(sp, format!("not supported: Field type '{field_type}'"))
                    .with_hint(format!("harmesh's fields: {}", known.join(", "))),
            );
        }
        self.model.fields.insert(
            t,
            Field {
                tag: t,
                kind: field_type.to_string(),
                options: Default::default(),
            },
        );
        self.model.centerlines.shift_remove(&t);
        Ok(())
    }

    pub(super) fn field_option(
        &mut self,
        sp: &Span,
        id: &Expr,
        option: &str,
        value: &Expr,
    ) -> Result<()> {
        let t = self.tag(id)?;
        let Some(kind) = self.model.fields.get(&t).map(|f| f.kind.clone()) else {
            return Err(
                Error::script(&id.span, format!("Field[{t}] is not defined"))
                    .with_hint(format!("define it first, e.g. Field[{t}] = MathEval;")),
            );
        };
        let Some(option) = fields::canonical_option(&kind, option) else {
            let known = fields::options_of(&kind).unwrap_or_default();
            return Err(
                Error::script(sp, format!("unknown option '{option}' of a {kind} field"))
                    .with_hint(format!("the options of {kind}: {}", known.join(", "))),
            );
        };
        if kind == "Restrict" && matches!(option, "PointsList" | "CurvesList") {
            self.warn_once(
                "restrict lines",
                &format!("Field[{t}].{option} has no effect: harmesh meshes points and lines with the surfaces they bound (SurfacesList, with IncludeBoundary = 1)"),
            );
        }
        if kind == "Distance" && option == "Sampling" {
            self.warn_once(
                "distance sampling",
                &format!("Field[{t}].Sampling has no effect: harmesh's Distance is exact, not measured to sample points"),
            );
        }
        let v = match (option, self.eval(value)?) {
            ("F", Value::Str(f)) => {
                check_math_eval(&f, value)?;
                FieldValue::Str(f)
            }
            ("F" | "FileName", other @ (Value::Num(_) | Value::List(_))) => {
                return Err(Error::script(
                    &value.span,
                    format!(
                        "Field option {option} must be a string, got {}",
                        other.type_name()
                    ),
                ))
            }
            (_, Value::Num(x)) => FieldValue::Num(x),
            (_, Value::List(l)) => FieldValue::List(l),
            (_, Value::Str(s)) => FieldValue::Str(s),
        };
        if kind == "Centerline" && option == "FileName" {
            let FieldValue::Str(name) = &v else {
                unreachable!()
            };
            let path = self.centerline_file(&value.span, name)?;
            let lines = crate::io::centerlines::read_centerlines(&path)
                .map_err(|e| e.within_statement(sp))?;
            log::info(&format!(
                "Field[{t}]: {} centerline points, {} segments, {:.4} long, from '{}'{}",
                lines.points.len(),
                lines.segments.len(),
                lines.length(),
                path.display(),
                if lines.file_radius.is_some() {
                    " (with radii)"
                } else {
                    ""
                }
            ));
            self.read_files.push(path);
            self.model.centerlines.insert(t, std::sync::Arc::new(lines));
        }
        self.model
            .fields
            .get_mut(&t)
            .expect("checked above")
            .options
            .insert(option.to_string(), v);
        Ok(())
    }

    /// The centerline file a script names: where it is missing and a file of
    /// the same name with the other extension (.vtk / .msh) exists, that one,
    /// with a warning (Gmsh's own bypass benchmark names a file it never had).
    fn centerline_file(&self, span: &Span, name: &str) -> Result<PathBuf> {
        let path = self.resolve(name);
        if path.is_file() {
            return Ok(path);
        }
        let other = match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("vtk") => Some(path.with_extension("msh")),
            Some(e) if e.eq_ignore_ascii_case("msh") => Some(path.with_extension("vtk")),
            _ => None,
        };
        if let Some(o) = other.filter(|o| o.is_file()) {
            log::warn(&format!(
                "centerline file '{}' does not exist; '{}' is read instead",
                path.display(),
                o.display()
            ));
            return Ok(o);
        }
        Err(Error::script(
            span,
            format!("the centerline file '{}' does not exist", path.display()),
        ))
    }

    pub(super) fn field_run(&mut self, sp: &Span, id: &Expr) -> Result<()> {
        let t = self.tag(id)?;
        let Some(kind) = self.model.fields.get(&t).map(|f| f.kind.clone()) else {
            return Err(Error::script(
                &id.span,
                format!("Field[{t}] is not defined"),
            ));
        };
        if kind != "Centerline" {
            return Err(Error::script(
                sp,
                format!("Field[{t}].run: a {kind} field has no actions to run"),
            )
            .with_hint("only a Centerline field runs (its caps, volume and layers)"));
        }
        if !self.model.centerlines.contains_key(&t) && !has_open_ends(&self.model) {
            return Err(Error::script(sp, format!("Field[{t}] has no FileName")).with_hint(format!(
                "set Field[{t}].FileName = \"centerlines.vtk\"; (VMTK's centerlines), or leave it out on a vessel with open ends to have harmesh compute them"
            )));
        }
        let extension = crate::fields::centerline::num(&self.model, t, "FlowExtension");
        if extension != 0.0 {
            if !(extension > 0.0 && extension <= 100.0) {
                return Err(Error::script(
                    sp,
                    format!("Field[{t}].FlowExtension = {extension}: a length in radii above 0 and at most 100"),
                ));
            }
            if !self.model.curves.is_empty() {
                return Err(Error::script(
                    sp,
                    "FlowExtension changes the open ends: run the field before CreateTopology",
                ));
            }
            let mut ends = 0;
            for s in self.model.surfaces.values_mut() {
                let (tris, n) = crate::vessel::extend::flow_extensions(
                    &mut self.model.nodes,
                    &s.triangles,
                    extension,
                );
                s.triangles = tris;
                ends += n;
            }
            log::info(&format!(
                "Field[{t}]: {ends} open end(s) extended by {extension} radii"
            ));
        }
        if !self.model.centerlines.contains_key(&t) {
            let tris: Vec<[u32; 3]> = self
                .model
                .surfaces
                .values()
                .flat_map(|s| s.triangles.iter().copied())
                .collect();
            let lines = crate::timing::time("centerlines", || {
                crate::vessel::skeleton::centerlines(&self.model.nodes, &tris)
            })
            .map_err(|e| e.within_statement(sp))?;
            log::info(&format!(
                "Field[{t}]: centerlines computed from the surface: {} points, {} segments, {:.4} long",
                lines.points.len(),
                lines.segments.len(),
                lines.length()
            ));
            self.model.centerlines.insert(t, std::sync::Arc::new(lines));
        }
        if self.model.curves.is_empty() {
            self.create_topology();
        }
        let done =
            crate::vessel::setup::run(&mut self.model, t).map_err(|e| e.within_statement(sp))?;
        log::info(&format!("Field[{t}].run: {done}"));
        Ok(())
    }

    pub(super) fn curve_loop(&mut self, tag: &Expr, curves: &Expr) -> Result<()> {
        let t = self.tag(tag)?;
        let list = self.tags(curves)?;
        for &c in &list {
            if !self.model.curves.contains_key(&c.abs()) {
                return Err(Error::script(
                    &curves.span,
                    format!("Curve {} does not exist", c.abs()),
                )
                .with_hint(self.existing_hint(1)));
            }
        }
        if list.is_empty() {
            return Err(Error::script(
                &curves.span,
                "a Curve Loop needs at least one curve",
            ));
        }
        self.model.curve_loops.insert(t, list);
        Ok(())
    }

    pub(super) fn point_def(&mut self, tag: &Expr, coords: &Expr) -> Result<()> {
        let t = self.tag(tag)?;
        let c = match self.eval(coords)? {
            Value::List(l) if l.len() == 3 || l.len() == 4 => l,
            Value::List(l) => {
                return Err(Error::script(
                    &coords.span,
                    format!(
                        "a Point needs {{x, y, z}} or {{x, y, z, lc}}, got {} numbers",
                        l.len()
                    ),
                ))
            }
            other => {
                return Err(Error::script(
                    &coords.span,
                    format!(
                        "a Point needs {{x, y, z}} or {{x, y, z, lc}}, got {}",
                        other.type_name()
                    ),
                ))
            }
        };
        if c.iter().any(|x| !x.is_finite()) {
            return Err(Error::script(
                &coords.span,
                "a Point's coordinates must be finite",
            ));
        }
        if c.len() == 4 {
            self.warn_once("point size", "a Point's mesh size (its 4th number) has no effect: harmesh meshes no geometry lines; a Distance and a Threshold field make a size near it");
        }
        self.model.points.insert(t, [c[0], c[1], c[2]]);
        Ok(())
    }

    pub(super) fn plane_surface(&mut self, tag: &Expr, loops: &Expr) -> Result<()> {
        let t = self.tag(tag)?;
        let list = self.tags(loops)?;
        let [outer] = list.as_slice() else {
            return Err(Error::script(
                &loops.span,
                format!(
                    "a Plane Surface of {} curve loops: harmesh meshes one loop (no holes)",
                    list.len()
                ),
            ));
        };
        if !self.model.curve_loops.contains_key(&outer.abs()) {
            return Err(Error::script(
                &loops.span,
                format!("Curve Loop {} does not exist", outer.abs()),
            ));
        }
        if self.model.has_entity(2, t) && !self.model.plane_surfaces.contains_key(&t) {
            return Err(Error::script(
                &tag.span,
                format!("Surface {t} already exists"),
            ));
        }
        self.model.plane_surfaces.insert(
            t,
            PlaneSurface {
                tag: t,
                curve_loop: outer.abs(),
            },
        );
        Ok(())
    }
}

fn has_open_ends(model: &crate::model::Model) -> bool {
    model.surfaces.values().any(|s| {
        let topo = crate::mesh::topology::EdgeTopology::build(&s.triangles);
        let open = topo.boundary_edges().next().is_some();
        open
    })
}
