//! Triangle meshes as the pipeline takes them: numbered vertex attributes (1 to 4 floats
//! per vertex, like OpenGL's vertex attribute arrays) and triangle indices.

use crate::{Error, Result};

/// One vertex attribute array: `components` floats per vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct Attribute {
    components: usize,
    data: Vec<f32>,
}

impl Attribute {
    /// Floats per vertex (1..=4).
    pub fn components(&self) -> usize {
        self.components
    }

    /// The raw data, `components` floats per vertex.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// Number of vertices.
    pub fn len(&self) -> usize {
        self.data.len() / self.components
    }

    /// True when the array holds no vertex.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Vertex `i`, missing components filled as OpenGL does: (0, 0, 0, 1).
    ///
    /// ```
    /// use texfilter::mesh::Mesh;
    /// let mut m = Mesh::new();
    /// m.set_attribute(1, 2, vec![0.25, 0.5, 0.75, 1.0]).unwrap();
    /// let uv = m.attribute(1).unwrap();
    /// assert_eq!(uv.get(1), glam::Vec4::new(0.75, 1.0, 0.0, 1.0));
    /// ```
    #[inline]
    pub fn get(&self, i: usize) -> glam::Vec4 {
        use glam::Vec4;
        // One arm per component count, not a copy of `components` floats: a copy of a
        // length known only at run time was a call to memcpy per attribute per vertex, a
        // tenth of the 2-million-triangle frame's vertex stage.
        match self.data[i * self.components..][..self.components] {
            [x] => Vec4::new(x, 0.0, 0.0, 1.0),
            [x, y] => Vec4::new(x, y, 0.0, 1.0),
            [x, y, z] => Vec4::new(x, y, z, 1.0),
            [x, y, z, w] => Vec4::new(x, y, z, w),
            _ => unreachable!("set_attribute takes 1 to 4 components"),
        }
    }
}

/// A mesh: attribute 0 is the position by convention of the built-in shaders.
///
/// ```
/// use texfilter::mesh::Mesh;
/// let mut m = Mesh::new();
/// m.set_attribute(0, 2, vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0]).unwrap();
/// m.set_indices(vec![[0, 1, 2]]);
/// assert_eq!(m.validate().unwrap(), 3);
/// m.set_indices(vec![[0, 1, 3]]);
/// assert!(m.validate().is_err()); // index 3 out of range
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    attributes: Vec<Option<Attribute>>,
    indices: Vec<[u32; 3]>,
}

/// Largest attribute index accepted (OpenGL guarantees 16 attributes).
pub const MAX_ATTRIBUTES: usize = 16;

impl Mesh {
    /// An empty mesh.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets attribute `index` to `data`, `components` floats per vertex.
    pub fn set_attribute(&mut self, index: usize, components: usize, data: Vec<f32>) -> Result<()> {
        if index >= MAX_ATTRIBUTES {
            return Err(Error::invalid(format!(
                "attribute index {index} out of range (at most {})",
                MAX_ATTRIBUTES - 1
            )));
        }
        if !(1..=4).contains(&components) {
            return Err(Error::invalid(format!(
                "attribute {index}: {components} components per vertex (expected 1 to 4)"
            )));
        }
        if data.len() % components != 0 {
            return Err(Error::invalid(format!(
                "attribute {index}: {} floats is not a whole number of {components}-component vertices",
                data.len()
            )));
        }
        if self.attributes.len() <= index {
            self.attributes.resize(index + 1, None);
        }
        self.attributes[index] = Some(Attribute { components, data });
        Ok(())
    }

    /// Sets the triangles (checked against the vertex count by [`Mesh::validate`]).
    pub fn set_indices(&mut self, indices: Vec<[u32; 3]>) {
        self.indices = indices;
    }

    /// Attribute `index`, if set.
    pub fn attribute(&self, index: usize) -> Option<&Attribute> {
        self.attributes.get(index).and_then(Option::as_ref)
    }

    /// The triangles.
    pub fn indices(&self) -> &[[u32; 3]] {
        &self.indices
    }

    /// Checks that the mesh can be drawn; returns the vertex count.
    ///
    /// Rules: attribute 0 (position) exists, every attribute has the same vertex count, and
    /// every index is below it.
    pub fn validate(&self) -> Result<usize> {
        let position = self
            .attribute(0)
            .ok_or_else(|| Error::invalid("mesh has no position attribute (attribute 0)"))?;
        let n = position.len();
        for (i, a) in self.attributes.iter().enumerate() {
            if let Some(a) = a {
                if a.len() != n {
                    return Err(Error::invalid(format!(
                        "attribute {i} has {} vertices but attribute 0 has {n}",
                        a.len()
                    )));
                }
            }
        }
        for (t, tri) in self.indices.iter().enumerate() {
            if let Some(&bad) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(Error::invalid(format!(
                    "triangle {t} uses vertex {bad} but the mesh has {n} vertices"
                )));
            }
        }
        Ok(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn attributes_of_every_width_fill_the_missing_components_as_opengl_does() {
        // OpenGL reads a vertex attribute of fewer than four components as (x, 0, 0, 1),
        // (x, y, 0, 1) or (x, y, z, 1). Three vertices of each width, read by index.
        let mut m = Mesh::new();
        for c in 1..=4 {
            let data: Vec<f32> = (0..3 * c).map(|k| (10 * c + k) as f32).collect();
            m.set_attribute(c, c, data).unwrap();
        }
        for c in 1..=4usize {
            let a = m.attribute(c).unwrap();
            for i in 0..3 {
                let mut want = [0.0, 0.0, 0.0, 1.0];
                for (k, w) in want.iter_mut().enumerate().take(c) {
                    *w = (10 * c + i * c + k) as f32;
                }
                assert_eq!(
                    a.get(i),
                    Vec4::from_array(want),
                    "{c} components, vertex {i}"
                );
            }
        }
    }
}
