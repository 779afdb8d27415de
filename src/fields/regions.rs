//! Region fields: `VIn` inside a region, `VOut` outside, Gmsh's `Box`,
//! `Ball` and `Cylinder`. Box and Ball ramp linearly from `VIn` to `VOut`
//! over `Thickness` outside the region (0: a step at its boundary).

use super::{Field, FieldOption, Options};
use crate::mesh::vec3::Point;

pub const BOX: &[FieldOption] = &[
    ("VIn", "1e22", "the value inside the box"),
    ("VOut", "1e22", "the value outside it"),
    ("XMin", "0", "the box: x from"),
    ("XMax", "0", "x to"),
    ("YMin", "0", "y from"),
    ("YMax", "0", "y to"),
    ("ZMin", "0", "z from"),
    ("ZMax", "0", "z to"),
    (
        "Thickness",
        "0",
        "VIn goes over to VOut linearly over this distance outside the box",
    ),
];

pub const BALL: &[FieldOption] = &[
    ("VIn", "1e22", "the value inside the ball"),
    ("VOut", "1e22", "the value outside it"),
    ("Radius", "0", "the ball's radius"),
    ("XCenter", "0", "its centre"),
    ("YCenter", "0", ""),
    ("ZCenter", "0", ""),
    (
        "Thickness",
        "0",
        "VIn goes over to VOut linearly over this distance outside the ball",
    ),
];

pub const CYLINDER: &[FieldOption] = &[
    ("VIn", "1e22", "the value inside the cylinder"),
    ("VOut", "1e22", "the value outside it"),
    ("Radius", "0", "the cylinder's radius"),
    (
        "XAxis",
        "0",
        "its axis, from the centre to one end (the cylinder is twice as long)",
    ),
    ("YAxis", "0", ""),
    ("ZAxis", "1", ""),
    ("XCenter", "0", "the middle of its axis"),
    ("YCenter", "0", ""),
    ("ZCenter", "0", ""),
];

/// `VIn` at distance 0 from the region, `VOut` at `thickness` and beyond.
fn ramp(v_in: f64, v_out: f64, thickness: f64, distance: f64) -> f64 {
    if distance <= 0.0 {
        v_in
    } else if thickness <= 0.0 || distance >= thickness {
        v_out
    } else {
        v_in + distance / thickness * (v_out - v_in)
    }
}

pub struct BoxField {
    v_in: f64,
    v_out: f64,
    lo: Point,
    hi: Point,
    thickness: f64,
}

impl BoxField {
    pub fn new(o: &Options) -> Self {
        BoxField {
            v_in: o.num("VIn"),
            v_out: o.num("VOut"),
            lo: [o.num("XMin"), o.num("YMin"), o.num("ZMin")],
            hi: [o.num("XMax"), o.num("YMax"), o.num("ZMax")],
            thickness: o.num("Thickness"),
        }
    }
}

impl Field for BoxField {
    fn value(&self, p: Point) -> f64 {
        let inside = (0..3).all(|k| p[k] >= self.lo[k] && p[k] <= self.hi[k]);
        if inside {
            return self.v_in;
        }
        let d2: f64 = (0..3)
            .map(|k| {
                let d = (self.lo[k] - p[k]).max(p[k] - self.hi[k]).max(0.0);
                d * d
            })
            .sum();
        ramp(self.v_in, self.v_out, self.thickness, d2.sqrt())
    }
}

pub struct Ball {
    v_in: f64,
    v_out: f64,
    centre: Point,
    radius: f64,
    thickness: f64,
}

impl Ball {
    pub fn new(o: &Options) -> Self {
        Ball {
            v_in: o.num("VIn"),
            v_out: o.num("VOut"),
            centre: [o.num("XCenter"), o.num("YCenter"), o.num("ZCenter")],
            radius: o.num("Radius"),
            thickness: o.num("Thickness"),
        }
    }
}

impl Field for Ball {
    fn value(&self, p: Point) -> f64 {
        let d = crate::mesh::vec3::dist(p, self.centre);
        if d <= self.radius {
            return self.v_in;
        }
        ramp(self.v_in, self.v_out, self.thickness, d - self.radius)
    }
}

pub struct Cylinder {
    v_in: f64,
    v_out: f64,
    centre: Point,
    axis: Point,
    radius: f64,
}

impl Cylinder {
    pub fn new(o: &Options) -> Self {
        Cylinder {
            v_in: o.num("VIn"),
            v_out: o.num("VOut"),
            centre: [o.num("XCenter"), o.num("YCenter"), o.num("ZCenter")],
            axis: [o.num("XAxis"), o.num("YAxis"), o.num("ZAxis")],
            radius: o.num("Radius"),
        }
    }
}

impl Field for Cylinder {
    fn value(&self, p: Point) -> f64 {
        use crate::mesh::vec3::{dot, norm, scale, sub};
        let d = sub(p, self.centre);
        let a2 = dot(self.axis, self.axis);
        if a2 <= 0.0 {
            return self.v_out;
        }
        // where along the axis: -1 and 1 at the ends
        let along = dot(d, self.axis) / a2;
        let off_axis = norm(sub(d, scale(self.axis, along)));
        if off_axis < self.radius && along.abs() < 1.0 {
            self.v_in
        } else {
            self.v_out
        }
    }
}
