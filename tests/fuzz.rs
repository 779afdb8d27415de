//! Property tests (bounded: a few hundred cases each, well under a second): the
//! STL reader and the .geo parser return an error or a value on any input,
//! never a panic.

use std::sync::Arc;

use harmesh::diag::SourceFile;
use harmesh::geo::parser::parse_script;
use harmesh::io::stl::parse_stl;
use proptest::prelude::*;

const ASCII_STL: &str = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

fn binary_stl(n: u32) -> Vec<u8> {
    let mut d = vec![0u8; 80];
    d.extend_from_slice(&n.to_le_bytes());
    for i in 0..n {
        d.extend_from_slice(&[0u8; 12]);
        for v in [[0.0f32, 0.0, i as f32], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            for x in v {
                d.extend_from_slice(&x.to_le_bytes());
            }
        }
        d.extend_from_slice(&[0, 0]);
    }
    d
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    #[test]
    fn stl_reader_never_panics_on_random_bytes(data in proptest::collection::vec(any::<u8>(), 0..600)) {
        let _ = parse_stl(&data);
    }

    #[test]
    fn stl_reader_never_panics_on_mutated_files(
        which in 0..2usize,
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8),
        cut in any::<usize>(),
    ) {
        let mut data = if which == 0 { ASCII_STL.as_bytes().to_vec() } else { binary_stl(3) };
        for (pos, byte) in edits {
            let i = pos % data.len();
            data[i] = byte;
        }
        let keep = cut % (data.len() + 1);
        data.truncate(keep.max(data.len() / 2));
        let _ = parse_stl(&data);
    }

    #[test]
    fn geo_parser_never_panics(tokens in proptest::collection::vec(prop_oneof![
        Just("Merge"), Just("\"a.stl\""), Just(";"), Just("Compound"), Just("Surface"), Just("Loop"), Just("Volume"),
        Just("("), Just(")"), Just("{"), Just("}"), Just("["), Just("]"), Just("="), Just("+="), Just(","), Just(":"),
        Just("1"), Just("2.5e-3"), Just("x"), Just("l"), Just("For"), Just("In"), Just("EndFor"), Just("If"), Just("Else"),
        Just("EndIf"), Just("Mesh.MeshSizeFactor"), Just("Physical"), Just("+"), Just("-"), Just("*"), Just("^"), Just("?"),
        Just("#"), Just("//"), Just("/*"), Just("*/"), Just("\n"), Just("DefineConstant"), Just("Printf"), Just("Field"),
        Just("Point"), Just("Sqrt"), Just("\""),
    ], 0..40)) {
        let text = tokens.join(" ");
        let file = Arc::new(SourceFile { path: "fuzz.geo".into(), text: text.clone() });
        match parse_script(file) {
            // errors render (line, column, caret) without panicking either
            Err(e) => { let _ = e.to_string(); }
            // what parses also evaluates to a value or an error
            Ok(_) => {
                let dir = std::env::temp_dir().join("harmesh-fuzz-none");
                let mut ev = harmesh::geo::Evaluator::new(&Default::default());
                if let Err(e) = ev.run_source(&dir.join("fuzz.geo"), text) {
                    let _ = e.to_string();
                }
            }
        }
    }
}
