//! The camera: gluLookAt and gluPerspective conventions.

use glam::{Mat4, Quat, Vec3, Vec4};

use crate::{Error, Result};

/// A perspective camera with gluLookAt / gluPerspective conventions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up direction (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_degrees: f32,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
}

impl Camera {
    /// Checks that the camera defines a view: eye differs from target, up is not along the
    /// view direction, the field of view is in (0, 180), 0 < near < far.
    pub fn validate(&self) -> Result<()> {
        let dir = self.target - self.eye;
        if !dir.is_finite() || dir.length() < 1e-9 {
            return Err(Error::invalid(format!(
                "camera eye {} equals target {}: no view direction",
                self.eye, self.target
            )));
        }
        if dir.normalize().cross(self.up).length() < 1e-6 {
            return Err(Error::invalid(format!(
                "camera up {} is parallel to the view direction",
                self.up
            )));
        }
        if !(self.fov_y_degrees > 0.0 && self.fov_y_degrees < 180.0) {
            return Err(Error::invalid(format!(
                "field of view {} degrees out of range (0, 180)",
                self.fov_y_degrees
            )));
        }
        if !(self.near > 0.0 && self.far > self.near) {
            return Err(Error::invalid(format!(
                "near {} and far {} must satisfy 0 < near < far",
                self.near, self.far
            )));
        }
        Ok(())
    }

    /// projection * view for an image of the given aspect (width / height).
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        perspective(self.fov_y_degrees, aspect, self.near, self.far)
            * look_at(self.eye, self.target, self.up)
    }

    /// This camera turned by `degrees` about its view axis (counter-clockwise as seen).
    pub fn rolled(mut self, degrees: f32) -> Self {
        let axis = (self.target - self.eye).normalize();
        self.up = Quat::from_axis_angle(axis, -degrees.to_radians()) * self.up;
        self
    }
}

/// gluPerspective: right-handed eye space looking down -z, NDC depth in [-1, 1].
pub fn perspective(fov_y_degrees: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / (fov_y_degrees.to_radians() * 0.5).tan();
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, (far + near) / (near - far), -1.0),
        Vec4::new(0.0, 0.0, 2.0 * far * near / (near - far), 0.0),
    )
}

/// gluLookAt: the eye at the origin looking down -z, `up` projected to +y.
pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}
