"""The native module: bytes in, bytes out (see harmesh/__init__.py)."""

from typing import List, Optional, Tuple

class HarmeshError(RuntimeError): ...

def remesh(
    points: bytes,
    triangles: bytes,
    size: Optional[float] = ...,
    size_min: Optional[float] = ...,
    size_max: Optional[float] = ...,
    feature_angle: Optional[float] = ...,
    chordal_error: Optional[float] = ...,
    threads: Optional[int] = ...,
) -> Tuple[bytes, bytes]: ...
def tetrahedralize(points: bytes, triangles: bytes, threads: Optional[int] = ...) -> Tuple[bytes, bytes]: ...
def run(
    script: str,
    is_path: bool,
    setnumber: List[Tuple[str, float]],
    setstring: List[Tuple[str, str]],
    dim: int,
    threads: Optional[int] = ...,
) -> dict: ...
def read(path: str) -> Tuple[bytes, bytes, bytes]: ...
def quality(points: bytes, triangles: bytes) -> bytes: ...
def stats(points: bytes, triangles: bytes, tetrahedra: bytes) -> str: ...
