//! The rig diff as text for people: one section per kind of change, the worst first, sizes in
//! scene units with their ratio to the character's size.

use std::fmt::Write;

use super::matching::MatchedBy;
use super::report::RigDiff;

/// At most this many entries are listed per section; the count says how many there are.
const LISTED_PER_SECTION: usize = 20;

impl RigDiff {
    /// The report as lines of text.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let size = self.size;
        let rel = |d: f32| format!("{d:.6} ({:.1e} × size)", d / size);
        let _ = writeln!(
            s,
            "joints: {} in A, {} in B (size {size:.4})",
            self.joints[0], self.joints[1]
        );
        section(&mut s, "renamed", &self.renamed, |r| {
            let by = match r.matched_by {
                MatchedBy::Name => "name",
                MatchedBy::Humanoid => "humanoid bone",
                MatchedBy::Position => "place and parent",
            };
            format!("{} -> {} (matched by {by})", r.from, r.to)
        });
        section(&mut s, "added", &self.added, |n| n.clone());
        section(&mut s, "removed", &self.removed, |n| n.clone());
        section(&mut s, "re-parented", &self.reparented, |r| {
            format!(
                "{}: parent {} -> {}",
                r.joint,
                r.from.as_deref().unwrap_or("(root)"),
                r.to.as_deref().unwrap_or("(root)")
            )
        });
        section(&mut s, "rest transforms changed", &self.rest, |r| {
            format!(
                "{}: moved {}, turned {:.4}°, scale changed by {:.6}",
                r.joint,
                rel(r.translation),
                r.rotation_deg,
                r.scale
            )
        });
        section(&mut s, "joints moved in the rest pose", &self.moved, |m| {
            format!(
                "{}: moved {}, turned {:.4}°",
                m.joint,
                rel(m.distance),
                m.rotation_deg
            )
        });
        section(&mut s, "inverse bind matrices changed", &self.bind, |b| {
            format!(
                "{}: translation {}, linear part {:.6}; bind error {:.2e} in A, {:.2e} in B",
                b.joint,
                rel(b.translation),
                b.linear,
                b.bind_error_a,
                b.bind_error_b
            )
        });
        section(&mut s, "meshes", &self.meshes, |m| {
            format!(
                "{}: {}",
                if m.mesh.is_empty() {
                    "(unnamed)"
                } else {
                    &m.mesh
                },
                m.problem
            )
        });
        let w = &self.weights;
        if w.changed > 0 {
            let _ = writeln!(
                s,
                "weights: {} of {} vertices changed (largest change {:.4})",
                w.changed, w.vertices, w.largest
            );
            for j in w.joints.iter().take(LISTED_PER_SECTION) {
                let _ = writeln!(
                    s,
                    "  {}: {} vertices, largest change {:.4}",
                    j.joint, j.vertices, j.largest
                );
            }
        } else if w.vertices > 0 {
            let _ = writeln!(s, "weights: {} vertices, none changed", w.vertices);
        }
        if let Some(p) = &self.poses {
            let _ = writeln!(
                s,
                "poses: {} applied, {} compared, largest displacement {}",
                p.poses,
                p.compared,
                rel(p.largest)
            );
            for r in p.regions.iter().take(LISTED_PER_SECTION) {
                let _ = writeln!(s, "  {}: {} in {}", r.joint, rel(r.displacement), r.pose);
            }
        }
        let _ = writeln!(
            s,
            "{}",
            if self.equal {
                "equal within tolerance"
            } else {
                "different"
            }
        );
        s
    }
}

fn section<T>(s: &mut String, title: &str, items: &[T], line: impl Fn(&T) -> String) {
    if items.is_empty() {
        return;
    }
    let _ = writeln!(s, "{title}: {}", items.len());
    for item in items.iter().take(LISTED_PER_SECTION) {
        let _ = writeln!(s, "  {}", line(item));
    }
    if items.len() > LISTED_PER_SECTION {
        let _ = writeln!(s, "  … and {} more", items.len() - LISTED_PER_SECTION);
    }
}
