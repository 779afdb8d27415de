# The cohort workflow's settings; any of them can be given on the command
# line instead: --config inputs=../shared/data sizes=[0.02,0.01]

# A folder of .stl/.msh files, or a CSV with a "path" column (and an
# optional "name" column); relative paths are from the working directory.
inputs: ../shared/data
# Mesh sizes: fractions of each input's bounding-box diagonal (size_unit:
# diagonal) or lengths in the input's units (size_unit: absolute).
sizes: [0.02, 0.01]
size_unit: diagonal
# 2: surface meshes; 3: tetrahedra too.
dim: 2
# A .geo template run per case with -setstring input PATH -setnumber size S
# (e.g. `Merge input; Compound Surface{1}; Mesh.MeshSizeMax = size;`);
# empty: the bare file is remeshed (`harmesh case.stl -2 -clmax S`).
template: ""
# More -setnumber NAME VALUE pairs for the template.
setnumber: {}
# The harmesh binary, and where the results go.
harmesh: harmesh
out: results/cohort
# Threads per case (-nt); Snakemake's --cores bounds the whole run.
threads: 1
