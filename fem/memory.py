"""Memory model of the FE contact builds: nodes and resident memory before a mesh is built.

The command line refuses a build whose estimate exceeds ``--max-memory`` (``check_resources``);
the model is the FE layer's knowledge (measured on its meshes), so it lives here, below the CLI.
"""
from __future__ import annotations

from lifepredict.errors import InputError, require_positive

__all__ = ["DEFAULT_MAX_MEMORY_GB", "FE_MESH_MODELS", "estimate_fe", "check_resources"]

#: Memory a single run may use without --max-memory (the box is shared; 4 GB is a laptop's share).
DEFAULT_MAX_MEMORY_GB = 4.0
#: Measured FE contact meshes (quiet box): nodes at the default mesh size and the exponent of
#: nodes ~ mesh_size^-k (graded meshes: 2D/axisymmetric k ~ 1.16 from 0.05 -> 0.025, 3D k ~ 2.0
#: from 0.15 -> 0.1), and resident memory per node (axisymmetric 3.5 kB, 2D 3.2 kB, 3D 22 kB
#: at 23 400 nodes, growing ~n^(1/3) with the fill of the 3D factorisation) on top of 0.15 GB
#: of interpreter and libraries.
FE_MESH_MODELS = {
    "axisymmetric": dict(ref_mesh=0.05, ref_nodes=14_162, k=1.16, kb_per_node=3.5, fill=0.0),
    "2d": dict(ref_mesh=0.05, ref_nodes=34_506, k=1.12, kb_per_node=3.2, fill=0.0),
    "3d": dict(ref_mesh=0.15, ref_nodes=10_440, k=2.0, kb_per_node=22.0, fill=1.0 / 3.0),
    # pin-on-disc-3d --far-field clamped: blocks ~R wide graded to the contact size (node count from
    # fem.scenes.pin_on_disc_3d_grid, not from k). Measured resident: 31 857 nodes 2.89 GB, 55 125
    # nodes 6.09 GB (Si3N4, R 0.794 mm, 0.2 N and 1 mN): 86 -> 108 kB per node, ~n^(1/3) as above
    "3d-clamped": dict(ref_mesh=0.15, ref_nodes=31_857, k=2.0, kb_per_node=78.0, fill=1.0 / 3.0),
}


def estimate_fe(kind: str, mesh_size: float, scale: float = 1.0) -> tuple[int, float]:
    """(nodes, memory GB) of an FE contact model of ``kind`` at relative ``mesh_size``.

    ``scale``: extra factor on the node count (e.g. a refined zone wider than the default).
    """
    m = FE_MESH_MODELS[kind]
    nodes = m["ref_nodes"] * scale * (m["ref_mesh"] / mesh_size) ** m["k"]
    per_node_kb = m["kb_per_node"] * max(nodes / 23_400, 1.0) ** m["fill"]
    return int(min(nodes, 1e18)), 0.15 + min(nodes * per_node_kb * 1e3 / 1e9, 1e18)


def check_resources(flag_hint: str, kind: str, mesh_size: float, max_memory_gb: float, scale: float = 1.0) -> None:
    """Refuse an FE build whose estimate exceeds ``max_memory_gb``, with the estimate and the limit.

    ``flag_hint`` names the input that sets the size (the caller's words: a flag or a file key).
    """
    require_positive("--max-memory", max_memory_gb, "GB")
    nodes, gb = estimate_fe(kind, mesh_size, scale)
    if gb > max_memory_gb:
        raise InputError(f"{flag_hint} would build ~{nodes:.3g} nodes needing ~{gb:.3g} GB of memory, above the limit "
                         f"of {max_memory_gb:g} GB (coarsen it, or raise the limit with --max-memory GB)")
