//! The plug: closes a pneumatic port (an end of the brake pipe, an unused branch).

use crate::components::*;

/// A closed end: takes no flow at its one port. Every port must be connected, so a pipe end
/// that is closed is connected to a plug rather than left dangling.
pub struct Plug {
    ports: Vec<PortSpec>,
}

pub const PLUG: Kind = Kind {
    name: "plug",
    doc: "Closes a pneumatic port: zero flow (a closed angle cock, the last car's brake-pipe end).",
    params: &[],
    build: |_| Ok(Box::new(Plug { ports: vec![PortSpec::new("port", PortKind::Pneumatic, PortRole::Flow)] })),
};

impl Component for Plug {
    fn ports(&self) -> &[PortSpec] {
        &self.ports
    }
    /// No outputs depend on anything: the plug adds nothing to the Jacobian.
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        Some(Vec::new())
    }
    fn flows(&self, io: &mut Io) {
        io.add_flow(0, 0.0);
    }
}
