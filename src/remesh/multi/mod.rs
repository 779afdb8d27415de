//! What several compounds share: solids that share walls remeshed in parts
//! (`junctions`), boundary lines discretised once for both neighbours
//! (`shared_lines`), and model curves laid on a remeshed surface (`curves`).

pub(crate) mod curves;
pub(crate) mod junctions;
pub(crate) mod shared_lines;
