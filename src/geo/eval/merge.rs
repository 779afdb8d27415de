//! `Merge`: STL and MSH files read into the model as discrete surfaces
//! (welded, cleaned, repaired as the options ask), `CreateTopology` (the
//! openings of the merged surfaces) and `Coherence`.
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
            return Err(Error::input(
                path,
                None,
                "no triangle is left once degenerate ones (a repeated corner, zero area) are removed: nothing to mesh",
            ));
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
            return Err(Error::input(
                path,
                None,
                "no triangle is left once degenerate ones (a repeated corner, zero area) are removed: nothing to mesh",
            ));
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
}
