//! `Merge`: STL and MSH files (or the API's arrays) read into the model as
//! discrete surfaces (welded, cleaned, repaired as the options ask),
//! `CreateTopology` (the openings of the merged surfaces), `Coherence`, and
//! what a bare mesh file on the command line means (`CreateGeometry`, one
//! compound and one volume per surface).
//!
//! Input: a file path and the evaluator's options. Output: surfaces in the
//! model, and one line of what was done per file.

use super::*;

impl Evaluator {
    /// `Merge "file";`: an STL file, or an ASCII MSH file's triangles.
    pub(super) fn merge(&mut self, path: &Path) -> Result<()> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let is_msh = match ext.as_str() {
            // an MSH file is an MSH file whatever its name says
            "stl" => io::msh_read::looks_like_msh(path),
            "msh" => true,
            _ => {
                return Err(Error::other(format!(
                    "not supported: Merge of '{}' (harmesh merges STL and MSH files)",
                    path.display()
                )))
            }
        };
        self.read_files.push(path.to_path_buf());
        if is_msh {
            self.merge_msh(path)
        } else {
            self.merge_stl(path)
        }
    }

    pub(super) fn merge_stl(&mut self, path: &Path) -> Result<()> {
        let (solids, _format) = crate::timing::time("read STL", || io::stl::read_stl(path))?;
        let corners: Vec<Point> = solids
            .iter()
            .flat_map(|s| s.triangles.iter().flatten().copied())
            .collect();
        if corners.is_empty() {
            return Err(Error::input(path, None, "the file has no triangles"));
        }
        crate::preflight::check_coordinates(corners.iter())
            .map_err(|e| Error::input(path, None, e.to_string()))?;
        let tol = weld::soup_tolerance(&corners, self.model.options.num("Geometry.Tolerance"));
        let welded = crate::timing::time("weld", || weld::weld(&corners, tol));
        let base = self.model.nodes.len() as u32;
        self.model.nodes.extend_from_slice(&welded.nodes);
        let mut corner = 0usize;
        let mut created = Vec::new();
        for solid in solids {
            let mut tris = Vec::with_capacity(solid.triangles.len());
            for _ in 0..solid.triangles.len() {
                let t = [0, 1, 2].map(|k| base + welded.corner_to_node[corner + k]);
                corner += 3;
                tris.push(t);
            }
            if tris.is_empty() {
                log::warn(&format!(
                    "{}: solid '{}' has no triangles; skipped",
                    path.display(),
                    solid.name
                ));
                continue;
            }
            let tag = self.model.next_surface_tag();
            created.extend(self.add_merged_surface(path, tag, solid.name, tris));
        }
        if created.is_empty() {
            return Err(nothing_left(path));
        }
        log::info(&format!(
            "Merged '{}': {} triangles, {} corners welded into {} nodes, surface(s) {}",
            path.display(),
            corners.len() / 3,
            corners.len(),
            welded.nodes.len(),
            join_tags(&created)
        ));
        Ok(())
    }

    /// A MSH file's triangles, one discrete surface per elementary entity,
    /// with the file's tag where it is free (as Gmsh keeps them); its nodes
    /// as they are (shared between entities, as the file says). Other
    /// elements are left out, with a note.
    pub(super) fn merge_msh(&mut self, path: &Path) -> Result<()> {
        let mesh = crate::timing::time("read MSH", || io::msh_read::read_msh(path))?;
        if mesh.triangles.is_empty() {
            return Err(Error::input(
                path,
                None,
                "the file has no triangles: harmesh merges surface meshes".to_string(),
            ));
        }
        crate::preflight::check_coordinates(mesh.nodes.iter())
            .map_err(|e| Error::input(path, None, e.to_string()))?;
        if !mesh.tetrahedra.is_empty() {
            log::warn(&format!(
                "Merge '{}': {} tetrahedra left out (only the triangles are merged)",
                path.display(),
                mesh.tetrahedra.len()
            ));
        }
        let base = self.model.nodes.len() as u32;
        self.model.nodes.extend_from_slice(&mesh.nodes);
        let mut by_entity: std::collections::BTreeMap<i32, Vec<[u32; 3]>> = Default::default();
        for (t, &e) in mesh.triangles.iter().zip(&mesh.triangle_entity) {
            by_entity.entry(e).or_default().push(t.map(|v| base + v));
        }
        let mut created = Vec::new();
        for (entity, tris) in by_entity {
            let own = Tag::try_from(entity).ok().filter(|t| {
                *t > 0
                    && !self.model.surfaces.contains_key(t)
                    && !self.model.compounds.contains_key(t)
            });
            let tag = own.unwrap_or_else(|| {
                let t = self.model.next_surface_tag();
                log::warn(&format!(
                    "Merge '{}': surface {entity} of the file is taken already; it becomes surface {t}",
                    path.display()
                ));
                t
            });
            created.extend(self.add_merged_surface(path, tag, format!("entity {entity}"), tris));
        }
        if created.is_empty() {
            return Err(nothing_left(path));
        }
        log::info(&format!(
            "Merged '{}': {} triangles on {} nodes, surface(s) {}",
            path.display(),
            mesh.triangles.len(),
            mesh.nodes.len(),
            join_tags(&created)
        ));
        Ok(())
    }

    /// Clean merged triangles (the repairs `Merge` applies, reported in one
    /// line) and add them as discrete surface `tag`.
    pub(super) fn add_merged_surface(
        &mut self,
        path: &Path,
        tag: Tag,
        name: String,
        tris: Vec<[u32; 3]>,
    ) -> Option<Tag> {
        let opts = clean::CleanOptions {
            repair_non_manifold: self.model.options.num("Mesh.RepairNonManifold") != 0.0,
            min_component_triangles: self
                .model
                .options
                .num("Geometry.MinComponentTriangles")
                .max(0.0) as usize,
        };
        let (tris, clean_report) =
            crate::timing::time("clean", || clean::clean(&mut self.model.nodes, tris, opts));
        let fixes = clean_report.summary();
        if !fixes.is_empty() {
            log::warn(&format!(
                "Merge '{}', surface {tag}: {fixes}",
                path.display()
            ));
        }
        if tris.is_empty() {
            log::warn(&format!(
                "Merge '{}': surface {tag} has no triangle left once repaired (every one degenerate); skipped",
                path.display()
            ));
            return None;
        }
        self.model.surfaces.insert(
            tag,
            DiscreteSurface {
                tag,
                triangles: tris,
                source: path.to_path_buf(),
                solid_name: name,
                clean_report,
            },
        );
        Some(tag)
    }

    /// Boundary loops of the discrete surfaces become discrete curves 1..N
    /// (a loop shared by two surfaces becomes one curve).
    pub(super) fn create_topology(&mut self) {
        let mut seen: HashMap<Vec<u32>, Tag> = HashMap::new();
        let surfaces: Vec<(Tag, Vec<[u32; 3]>)> = self
            .model
            .surfaces
            .values()
            .map(|s| (s.tag, s.triangles.clone()))
            .collect();
        for (stag, tris) in surfaces {
            let topo = topology::EdgeTopology::build(&tris);
            for lp in topology::boundary_loops(&tris, &topo) {
                let mut key = lp.clone();
                key.sort_unstable();
                if let Some(&c) = seen.get(&key) {
                    self.model.curves.get_mut(&c).unwrap().surfaces.push(stag);
                    continue;
                }
                let tag = self.model.next_curve_tag();
                seen.insert(key, tag);
                self.model.curves.insert(
                    tag,
                    DiscreteCurve {
                        tag,
                        nodes: lp,
                        closed: true,
                        surfaces: vec![stag],
                    },
                );
            }
        }
        log::info(&format!(
            "CreateTopology: {} discrete curve(s)",
            self.model.curves.len()
        ));
        self.log_openings();
    }

    /// Each boundary curve as an opening (centre, area, radius, normal), the
    /// largest marked, so a script can name the inlet without guessing.
    pub(super) fn log_openings(&self) {
        const SHOWN: usize = 20;
        let openings: Vec<(Tag, crate::mesh::openings::Opening)> = self
            .model
            .curves
            .values()
            .filter(|c| c.closed && c.nodes.len() >= 3)
            .map(|c| {
                let tris: Vec<[u32; 3]> = c
                    .surfaces
                    .iter()
                    .flat_map(|s| self.model.surfaces[s].triangles.iter().copied())
                    .collect();
                let o = crate::mesh::openings::opening(&self.model.nodes, &c.nodes, &tris);
                (c.tag, o)
            })
            .collect();
        let largest = openings
            .iter()
            .max_by(|a, b| a.1.area.total_cmp(&b.1.area))
            .map(|o| o.0);
        for (tag, o) in openings.iter().take(SHOWN) {
            log::info(&format!(
                "  Curve {tag}: {}{}",
                crate::mesh::openings::describe(o),
                if Some(*tag) == largest && openings.len() > 1 {
                    " - the largest opening"
                } else {
                    ""
                }
            ));
        }
        if openings.len() > SHOWN {
            log::info(&format!(
                "  ... and {} more (`harmesh stats --json` lists them all)",
                openings.len() - SHOWN
            ));
        }
    }

    /// Treat a bare STL file given on the command line as `Merge "file";`.
    pub fn merge_file(&mut self, path: &Path) -> Result<()> {
        self.merge(path)
    }

    /// Merge a triangle mesh given as arrays (the Python module's input) as
    /// `Merge` merges an STL file: coordinates checked, corners welded, the
    /// same repairs; `name` stands for the file in messages. Returns the new
    /// surfaces' tags.
    pub fn merge_arrays(
        &mut self,
        name: &str,
        points: &[Point],
        triangles: &[[u32; 3]],
    ) -> Result<Vec<Tag>> {
        let path = PathBuf::from(name);
        if let Some((i, t)) = triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&v| v as usize >= points.len()))
        {
            return Err(Error::other(format!(
                "{name}: triangle {i} refers to point {} of {} points",
                t.iter().max().unwrap_or(&0),
                points.len()
            )));
        }
        let corners: Vec<Point> = triangles
            .iter()
            .flat_map(|t| t.map(|v| points[v as usize]))
            .collect();
        if corners.is_empty() {
            return Err(Error::other(format!("{name}: no triangles")));
        }
        crate::preflight::check_coordinates(corners.iter())
            .map_err(|e| Error::other(format!("{name}: {e}")))?;
        let tol = weld::soup_tolerance(&corners, self.model.options.num("Geometry.Tolerance"));
        let welded = weld::weld(&corners, tol);
        let base = self.model.nodes.len() as u32;
        self.model.nodes.extend_from_slice(&welded.nodes);
        let tris: Vec<[u32; 3]> = welded
            .corner_to_node
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]].map(|v| base + v))
            .collect();
        let tag = self.model.next_surface_tag();
        let created: Vec<Tag> = self
            .add_merged_surface(&path, tag, name.to_string(), tris)
            .into_iter()
            .collect();
        if created.is_empty() {
            return Err(Error::other(format!(
                "{name}: no triangle is left once degenerate ones are removed: nothing to mesh"
            )));
        }
        Ok(created)
    }

    /// `CreateGeometry;`: the boundary loops become curves (if none exist
    /// yet) and every surface not in a compound becomes a compound of its own,
    /// remeshed in place.
    pub(super) fn create_geometry(&mut self) {
        if self.model.curves.is_empty() {
            self.create_topology();
        }
        let free: Vec<Tag> = self
            .model
            .surfaces
            .keys()
            .copied()
            .filter(|t| self.model.compound_of(*t).is_none())
            .collect();
        for t in free {
            self.model.compounds.insert(
                t,
                Compound {
                    tag: t,
                    members: vec![t],
                    style: CompoundStyle::InPlace,
                    part_of: None,
                },
            );
        }
    }

    /// What `harmesh file.stl -2` means: as if `CreateGeometry;` ran (one
    /// compound per surface, features at Mesh.RemeshFeatureAngle). Without a
    /// size given (`size_given`: -clmax or -clmin), the default size comes
    /// from the input (`size::bare_file_size`) instead of Gmsh's 0.1 × the
    /// diagonal. Returns the default size, before Mesh.MeshSizeMin/Max/Factor.
    pub fn remesh_every_surface(&mut self, size_given: bool) -> f64 {
        self.create_geometry();
        if !size_given {
            self.model.default_size = Some(crate::remesh::size::bare_file_size(&self.model));
        }
        self.model
            .default_size
            .unwrap_or_else(|| 0.1 * weld::bbox_diagonal(self.model.nodes.iter()))
    }

    /// `Surface Loop(t) = {t}; Volume(t) = {t};` for every discrete surface
    /// (what `harmesh file.stl -3` means).
    pub fn add_volume_per_surface(&mut self) {
        let tags: Vec<Tag> = self.model.surfaces.keys().copied().collect();
        for t in tags {
            self.model.surface_loops.insert(t, vec![t]);
            self.model.volumes.insert(t, vec![t]);
            log::info(&format!("Volume {t} bounded by Surface {t}"));
        }
    }
}

/// The error of a merged file whose every triangle is degenerate.
fn nothing_left(path: &Path) -> Error {
    Error::input(
        path,
        None,
        "no triangle is left once degenerate ones (a repeated corner, zero area) are removed: nothing to mesh",
    )
}
