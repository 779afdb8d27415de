//! `Compound Surface` / `Compound Curve` (which surfaces are remeshed
//! as one, in place or as a new entity) and `Physical` groups (tags and
//! names the output keeps).
//!
//! Input: the statement's tags and the model. Output: compounds and
//! physical groups in the model, or a located error naming what is missing.

use super::*;

impl Evaluator {
    pub(super) fn compound(
        &mut self,
        sp: &Span,
        kind: EntityKind,
        tag: Option<&Expr>,
        members: &Expr,
    ) -> Result<()> {
        let list = self.tags(members)?;
        match kind {
            EntityKind::Surface => {
                for &m in &list {
                    if !self.model.surfaces.contains_key(&m) {
                        return Err(Error::script(
                            &members.span,
                            format!("Surface {m} does not exist (a compound's members are merged discrete surfaces)"),
                        )
                        .with_hint(self.existing_hint(2)));
                    }
                    if let Some(c) = self.model.compound_of(m) {
                        if c.style == CompoundStyle::NewEntity {
                            return Err(Error::script(
                                &members.span,
                                format!("Surface {m} is already in Compound Surface {}", c.tag),
                            ));
                        }
                    }
                }
                if list.is_empty() {
                    return Err(Error::script(
                        &members.span,
                        "a Compound Surface needs at least one surface",
                    ));
                }
                let (t, style) = match tag {
                    Some(e) => {
                        let t = self.tag(e)?;
                        if self.model.surfaces.contains_key(&t) {
                            return Err(Error::script(
                                &e.span,
                                format!("Surface {t} already exists"),
                            ));
                        }
                        (t, CompoundStyle::NewEntity)
                    }
                    None => (list[0], CompoundStyle::InPlace),
                };
                // a surface given to a newer compound leaves any in-place one
                for m in &list {
                    self.model.compounds.retain(|_, c| {
                        !(c.style == CompoundStyle::InPlace && c.members.contains(m))
                    });
                }
                self.model.compounds.insert(
                    t,
                    Compound {
                        tag: t,
                        members: list,
                        style,
                        part_of: None,
                    },
                );
            }
            EntityKind::Curve => {
                for &m in &list {
                    if !self.model.curves.contains_key(&m) {
                        return Err(Error::script(&members.span, format!("Curve {m} does not exist")).with_hint(
                            if self.model.curves.is_empty() {
                                "the curves of a discrete surface are its boundary loops, created by CreateTopology;".to_string()
                            } else {
                                self.existing_hint(1)
                            },
                        ));
                    }
                }
                let t = match tag {
                    Some(e) => self.tag(e)?,
                    None => list[0],
                };
                self.model.compound_curves.insert(t, list);
            }
            _ => return Err(Error::script(sp, "not supported: Compound of this kind")),
        }
        Ok(())
    }

    pub(super) fn physical(
        &mut self,
        kind: EntityKind,
        id: &Expr,
        id2: Option<&Expr>,
        op: PhysicalOp,
        entities: &Expr,
    ) -> Result<()> {
        let dim = kind.dim();
        let (name, tag) = match (self.eval(id)?, id2) {
            (Value::Str(s), Some(e2)) => (Some(s), Some(self.tag(e2)?)),
            (Value::Str(s), None) => (Some(s), None),
            (Value::Num(x), None) => (None, Some(defined_tag(x, &id.span)?)),
            (v, _) => {
                return Err(Error::script(
                    &id.span,
                    format!(
                        "a physical group is named by a number or a string, got {}",
                        v.type_name()
                    ),
                ))
            }
        };
        let list = self.tags(entities)?;
        for &e in &list {
            if !self.model.has_entity(dim, e.abs()) {
                self.warn_once(
                    &format!("phys{dim}:{e}"),
                    &format!(
                        "Physical {}: {} {} does not exist",
                        kind.name(),
                        kind.name(),
                        e.abs()
                    ),
                );
            }
        }
        let existing = self.model.physicals.iter().position(|p| {
            p.dim == dim
                && match (&name, tag) {
                    (Some(n), None) => p.name.as_deref() == Some(n.as_str()),
                    (_, Some(t)) => p.tag == t,
                    (None, None) => false,
                }
        });
        match (existing, op) {
            (Some(i), PhysicalOp::Add) => {
                let g = &mut self.model.physicals[i];
                for e in list {
                    if !g.entities.contains(&e) {
                        g.entities.push(e);
                    }
                }
            }
            (Some(i), PhysicalOp::Remove) => self.model.physicals[i]
                .entities
                .retain(|e| !list.contains(e)),
            (Some(i), PhysicalOp::Set) => {
                let g = &mut self.model.physicals[i];
                g.entities = list;
                if name.is_some() {
                    g.name = name;
                }
            }
            (None, PhysicalOp::Remove) => {}
            (None, _) => {
                let tag = tag.unwrap_or_else(|| self.model.next_physical_tag());
                self.model.physicals.push(PhysicalGroup {
                    dim,
                    tag,
                    name,
                    entities: list,
                });
            }
        }
        Ok(())
    }
}
