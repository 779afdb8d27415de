//! The .geo language: grammar binding (`parser`), syntax tree (`ast`),
//! interpreter (`eval`) and C-style formatting for `Printf` (`printf`).

pub mod ast;
pub mod eval;
pub mod limits;
pub mod matheval;
pub mod parser;
pub mod printf;

pub use eval::{EvalSettings, Evaluator, Mesher, Value};
