//! The .geo language: grammar binding (`parser`), syntax tree (`ast`),
//! interpreter (`eval`) and C-style formatting for `Printf` (`printf`).

// The syntax tree and the parser are exposed for the fuzz tests only.
#[doc(hidden)]
pub mod ast;
pub(crate) mod eval;
pub(crate) mod limits;
pub(crate) mod matheval;
#[doc(hidden)]
pub mod parser;
pub(crate) mod printf;

pub use eval::{EvalSettings, Evaluator, Mesher, Value};
