//! What an asset holds that the renderer reads only in part or not at all, gathered while
//! it is read: one warning per feature (how often, and where first), so that a file of
//! 10,000 textured primitives says so in one line, not 10,000; and the counts of the
//! summary line printed when the scene loads.

/// One feature's warning.
struct Warning {
    feature: String,
    count: usize,
    first: String,
    says: String,
    /// About the file's materials: moot when the mesh's `material` replaces them.
    material: bool,
}

/// The warnings of one asset file, in the order their features were first met.
#[derive(Default)]
pub(crate) struct Notes {
    warnings: Vec<Warning>,
}

impl Notes {
    /// Counts one more `feature`, met at `at`; the first `says` is what the warning says.
    pub fn add(&mut self, feature: &str, at: impl Into<String>, says: &str) {
        self.push(feature, at.into(), says, false);
    }

    /// `add` for a feature of the file's materials.
    pub fn add_material(&mut self, feature: &str, at: impl Into<String>, says: &str) {
        self.push(feature, at.into(), says, true);
    }

    fn push(&mut self, feature: &str, at: String, says: &str, material: bool) {
        match self.warnings.iter_mut().find(|w| w.feature == feature) {
            Some(w) => w.count += 1,
            None => self.warnings.push(Warning {
                feature: feature.to_string(),
                count: 1,
                first: at,
                says: says.to_string(),
                material,
            }),
        }
    }

    /// One `warning:` line per feature of `file` (those about its materials only when
    /// they are used).
    pub fn lines(&self, file: &str, materials_used: bool) -> Vec<String> {
        self.warnings
            .iter()
            .filter(|w| materials_used || !w.material)
            .map(|w| {
                let at = match w.count {
                    1 => w.first.clone(),
                    n => format!("{n} times, first {}", w.first),
                };
                format!("warning: {file}: {} ({at}): {}", w.feature, w.says)
            })
            .collect()
    }
}

/// The counts of an asset's summary line.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
pub struct Counts {
    pub triangles: usize,
    /// Triangles whose material emits: lights.
    pub emitters: usize,
    pub materials: usize,
    pub textures: usize,
    pub cameras: usize,
    /// Lights the file places (KHR_lights_punctual, every kind).
    pub lights: usize,
}

impl Counts {
    /// `12 triangles, 2 emitters, ...`, the summary line's counts.
    pub fn phrase(&self) -> String {
        let n =
            |k: usize, one: &str, many: &str| format!("{k} {}", if k == 1 { one } else { many });
        [
            n(self.triangles, "triangle", "triangles"),
            n(self.emitters, "emitter", "emitters"),
            n(self.materials, "material", "materials"),
            n(self.textures, "texture", "textures"),
            n(self.cameras, "camera", "cameras"),
            n(self.lights, "light", "lights"),
        ]
        .join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_feature_met_often_is_one_warning_with_its_count() {
        let mut n = Notes::default();
        n.add("NORMAL", "primitive 0", "ignored");
        n.add("NORMAL", "primitive 1", "ignored");
        n.add_material("baseColorTexture", "material 2", "its mean");
        let all = n.lines("f.glb", true);
        assert_eq!(
            all,
            [
                "warning: f.glb: NORMAL (2 times, first primitive 0): ignored",
                "warning: f.glb: baseColorTexture (material 2): its mean"
            ]
        );
        assert_eq!(n.lines("f.glb", false).len(), 1, "material notes are moot");
        let c = Counts {
            triangles: 1,
            ..Counts::default()
        };
        assert!(c.phrase().starts_with("1 triangle, 0 emitters,"));
    }
}
