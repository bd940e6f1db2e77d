//! Node transform edits: only the components that differ from the rest pose are written, and a
//! `matrix` node is rewritten as TRS (animated and posed nodes must not use `matrix`).

use glam::Vec3;

use super::super::json_edit::{float_array, Edits, Node};
use crate::model::transform::Trs;

/// Writes the components of `new` that differ from `rest` into the node object.
pub(super) fn write_trs(edits: &mut Edits, text: &str, node: &Node, new: &Trs, rest: &Trs) {
    if node.member("matrix").is_some() {
        edits.remove_member(text, node, "matrix");
        if new.translation != Vec3::ZERO {
            edits.set_member(
                text,
                node,
                "translation",
                float_array(&new.translation.to_array()),
            );
        }
        edits.set_member(
            text,
            node,
            "rotation",
            float_array(&new.rotation.to_array()),
        );
        if new.scale != Vec3::ONE {
            edits.set_member(text, node, "scale", float_array(&new.scale.to_array()));
        }
        return;
    }
    if new.translation != rest.translation {
        edits.set_member(
            text,
            node,
            "translation",
            float_array(&new.translation.to_array()),
        );
    }
    if new.rotation != rest.rotation {
        edits.set_member(
            text,
            node,
            "rotation",
            float_array(&new.rotation.to_array()),
        );
    }
    if new.scale != rest.scale {
        edits.set_member(text, node, "scale", float_array(&new.scale.to_array()));
    }
}
