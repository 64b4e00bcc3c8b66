//! The kinematic scheme of the multibody model as SVG, drawn from the tree.
