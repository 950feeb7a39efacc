"""Save and load surrogate models with skops (no pickle: loading cannot run arbitrary code).

The file holds the fitted estimator with its training-set hash (``training_hash_``,
``source_table_hash_``), training envelope (``envelope_``), calibration window and the
sweep's provenance; ``load_model`` refuses files that contain any type outside the
short allow-list below.

Load time. ``import skops.io`` costs ~1 s (its trusted-type table imports every scikit-learn
estimator module: neighbors, svm, cluster, model_selection, ... and pytest), against ~15 ms
for reading our files, and scikit-learn itself ~1 s more. A WearSurrogate holds its GPs as
``surrogate.gp.FittedGP`` (numpy arrays and floats), so neither is needed to load or query
it. A file uses a few of skops' node kinds (objects of the allow-list, dict/list/tuple, JSON
scalars, builtin types as dict key types, numpy arrays and scalars, a RandomState in older
files), so ``load_model`` reads those itself, strictly: any other
node kind, type, protocol or malformed file goes through ``skops.io`` (its audit, its
errors). The objects are built the way skops builds them (``cls.__new__`` then
``__setstate__``, shared ``__id__`` -> one object, arrays by ``np.load(allow_pickle=False)``),
so the model is the same and predicts bit-identically (tests/test_startup.py compares both
readers attribute by attribute). Saving always goes through skops.

Files from before FittedGP hold scikit-learn GaussianProcessRegressor objects (``LEGACY_TYPES``);
``load_model`` refuses them with a pointer to ``convert_legacy_file``, which reads such a file
(skops, scikit-learn), replaces each GP by the FittedGP of its fitted attributes, checks that
both predict the same, and saves the new format.
"""
from __future__ import annotations

from pathlib import Path

from lifepredict.errors import InputError

from surrogate.model import WearSurrogate

MODEL_FILE = "model.skops"

# Everything a WearSurrogate file may contain beyond what skops trusts by default.
TRUSTED_TYPES = [
    "surrogate.model.WearSurrogate",
    "surrogate.gp.FittedGP",
]

# What a file of the format before surrogate.gp held in addition (read by convert_legacy_file only).
LEGACY_TYPES = [
    "sklearn.gaussian_process._gpr.GaussianProcessRegressor",
    "sklearn.gaussian_process.kernels.ConstantKernel",
    "sklearn.gaussian_process.kernels.Matern",
    "sklearn.gaussian_process.kernels.Product",
    "sklearn.gaussian_process.kernels.Sum",
    "sklearn.gaussian_process.kernels.WhiteKernel",
]


#: Resource limits of a model file, checked before anything is decompressed or built. The
#: shipped models hold 3.8 MB (WearSurrogate, 690 training rows: the GP's n^2 Cholesky factor is
#: nearly all of it) and 2.2 MB (gear surrogate) uncompressed. 256 MiB is n ~ 5 800 training
#: rows, 8x the shipped model and a GP fit (O(n^3)) of hours: no build writes more, and reading
#: it costs < 1 s. The zip's directory states every member's size (zipfile never inflates a
#: member past its stated size, and checks the CRC at its end), so a zip bomb or a copy whose
#: directory was damaged is refused from the directory alone.
MAX_MODEL_BYTES = 256 * 2**20
#: A WearSurrogate file has ~10 members (schema.json and one .npy per array); 10 000 is far above.
MAX_MODEL_MEMBERS = 10_000


class _Damaged(Exception):
    """The file is a damaged or foreign zip (bad CRC, truncated, inflated past its size)."""


def check_model_file(path) -> Path:
    """The size guard of a model file (``lifepredict.files.check_input_file``) and of its zip
    directory (members, stated uncompressed sizes), before skops or the light reader opens it."""
    import zipfile

    from lifepredict.files import check_input_file

    p, size = check_input_file(path, "surrogate model", MAX_MODEL_BYTES)
    if size == 0:
        raise InputError(f"surrogate model {p} is empty (0 bytes), not a skops model file")
    try:
        with zipfile.ZipFile(p, "r") as zf:
            infos = zf.infolist()
    except (zipfile.BadZipFile, zipfile.LargeZipFile, OSError, ValueError, EOFError, NotImplementedError,
            RuntimeError) as exc:  # NotImplementedError: a zip version/compression zipfile lacks
        raise InputError(f"surrogate model {p} is not a skops model file (not a readable zip: {exc}); "
                         "a damaged or truncated copy? rebuild or copy it again") from None
    if len(infos) > MAX_MODEL_MEMBERS:
        raise InputError(f"surrogate model {p} holds {len(infos)} members (a model has ~10, at most "
                         f"{MAX_MODEL_MEMBERS}); not a skops model file")
    # a member's stated compressed size beyond the file's own bytes is a damaged directory; zipfile
    # would ask the OS for that many bytes in one read (a bit flip in the size field: 2**29 bytes)
    over = [i.filename for i in infos if i.compress_size > size]
    if over:
        raise InputError(f"surrogate model {p} is damaged: member {over[0]!r} states a compressed size above "
                         f"the file's {size} bytes; rebuild it or copy it again")
    total = sum(i.file_size for i in infos)
    if total > MAX_MODEL_BYTES:
        raise InputError(f"surrogate model {p} unpacks to {total / 2**20:.4g} MiB, above the limit of "
                         f"{MAX_MODEL_BYTES / 2**20:.4g} MiB for a model file")
    return p


def _damaged(p: Path, exc: BaseException) -> InputError:
    return InputError(f"surrogate model {p} is damaged ({type(exc).__name__}: {exc}); rebuild it with "
                      "'lifepredict surrogate build' or copy it again")


def model_path(path) -> Path:
    """A model file, or the model.skops inside a build directory."""
    p = Path(path)
    return p / MODEL_FILE if p.is_dir() else p


def save_model(model: WearSurrogate, path) -> Path:
    import skops.io as sio

    if not hasattr(model, "gp_"):
        raise InputError("the surrogate is not fitted; nothing to save")
    p = model_path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    # Deflated: the GP's Cholesky factor L_ (n^2 doubles, most of the file) is lower
    # triangular, so half of it is zeros; the shipped model (~690 training rows) is ~2x smaller.
    import zipfile

    sio.dump(model, p, compression=zipfile.ZIP_DEFLATED)
    return p


def load_model(path) -> WearSurrogate:
    p = model_path(path)
    if not p.exists():
        raise InputError(f"no surrogate model at {p} (build one with 'lifepredict surrogate build')")
    return _read_checked(p, WearSurrogate)


def _read_checked(p: Path, cls, trusted=None):
    """The steps both loaders share, on an existing file ``p``: the size guard, the light reader
    (skops' own for anything it does not know; ``trusted``: the allow-list, default
    ``TRUSTED_TYPES``), then the object a ``cls``, its FittedGPs and attributes checked and its
    library versions noted."""
    check_model_file(p)
    try:
        model = read_skops_light(p, trusted)
    except _NotLight:
        model = _load_with_skops(p, trusted)
    except _Damaged as exc:
        raise _damaged(p, exc.__cause__ or exc) from None
    if not isinstance(model, cls):
        raise InputError(f"{p} holds a {type(model).__name__}, not a {cls.__name__}")
    _check_gps(model, p)
    _check_attributes(model, p)
    _note_versions(model, p)
    return model


def estimator_types(cls) -> list[str]:
    """The allow-list of a file holding a ``cls`` estimator built on FittedGP: the class's path,
    the paths files saved before a move name it by (``cls.PERSIST_ALIASES``, e.g. the gear
    surrogate's ``lifepredict.gears.surrogate_model.GearWearSurrogate``: both readers import that
    module, which re-exports the class, and ``load_estimator`` checks it is ``cls``) and FittedGP."""
    return [f"{cls.__module__}.{cls.__qualname__}", *getattr(cls, "PERSIST_ALIASES", ()), "surrogate.gp.FittedGP"]


def save_estimator(model, path) -> Path:
    """Save any fitted estimator of numpy arrays, FittedGPs and JSON-like attributes with skops
    (deflated), e.g. the gear wear surrogate (surrogate.gear_model)."""
    import zipfile

    import skops.io as sio

    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    from lifepredict.files import atomic_write

    atomic_write(p, lambda tmp: sio.dump(model, tmp, compression=zipfile.ZIP_DEFLATED))
    return p


def load_estimator(path, cls):
    """Load a ``cls`` saved by :func:`save_estimator`: the light reader with ``estimator_types(cls)``
    as the allow-list (skops' own reader and audit for anything it does not know)."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"no model file at {p}")
    return _read_checked(p, cls, estimator_types(cls))


def _check_gps(model, p: Path) -> None:
    """Every FittedGP of a loaded model (``gp_``, ``gp_low_``) consistent (``FittedGP.validate``),
    whichever reader built it: a file whose arrays were damaged or swapped is refused here."""
    from surrogate.gp import FittedGP

    for name in ("gp_", "gp_low_"):
        gp = getattr(model, name, None)
        if gp is None:
            continue
        if not isinstance(gp, FittedGP):
            raise InputError(f"surrogate model {p} holds a {type(gp).__name__} as its {name}, not a FittedGP")
        try:
            gp.validate()
        except (ValueError, TypeError) as exc:
            raise _damaged(p, exc) from None


def _check_attributes(model, p: Path) -> None:
    """The estimator's own check of its loaded attributes (``_validate_loaded``, surrogate.loaded),
    whichever reader built it: a file whose object tree was edited (a key renamed, a value of
    the wrong kind) is refused here rather than by a KeyError in its first query."""
    check = getattr(model, "_validate_loaded", None)
    if check is None:
        return
    try:
        check()
    except (ValueError, TypeError, KeyError, AttributeError, InputError) as exc:
        raise _damaged(p, exc) from None


def _note_versions(model, p: Path) -> None:
    """One warning line when the model was built under other major versions of its libraries
    (lifepredict.versions; recorded in ``provenance_["versions"]`` by the builds). A model from
    before versions were recorded says so only in the debug log: there is nothing to compare."""
    from lifepredict.progress import get_logger
    from lifepredict.versions import version_mismatch

    prov = getattr(model, "provenance_", None)
    recorded = prov.get("versions") if isinstance(prov, dict) else None
    if not isinstance(recorded, dict):   # absent, or not what a build writes: nothing to compare
        recorded = None
    line = version_mismatch(recorded, f"model {p.name}")
    if line:
        get_logger(__name__).log(30 if recorded else 10, line)


def _load_with_skops(p: Path, trusted=None):
    import skops.io as sio

    trusted = TRUSTED_TYPES if trusted is None else trusted

    try:
        untrusted = sio.get_untrusted_types(file=p)
    except Exception as exc:  # skops raises a variety of errors for non-skops files
        raise InputError(f"{p} is not a skops surrogate file: {exc}") from None
    unknown = sorted(set(untrusted) - set(trusted))
    if unknown and set(unknown) <= set(LEGACY_TYPES):
        raise InputError(f"{p} is a surrogate saved by an older lifepredict (scikit-learn GP objects): convert it "
                         "with surrogate.persist.convert_legacy_file(old, new), or rebuild it with "
                         "'lifepredict surrogate build'")
    if unknown:
        raise InputError(f"{p} contains types outside the surrogate allow-list, refusing to load: {unknown}")
    try:
        return sio.load(p, trusted=untrusted)
    except Exception as exc:  # noqa: BLE001 - skops' reader fails in many ways on a damaged file
        raise _damaged(p, exc) from None


# --------------------------------------------------------------------------- legacy files
def load_legacy_model(path) -> WearSurrogate:
    """A WearSurrogate file of the format before surrogate.gp, read by skops (needs scikit-learn),
    converted in memory (:func:`upgrade_legacy_model`)."""
    import skops.io as sio

    p = model_path(path)
    untrusted = sio.get_untrusted_types(file=p)
    unknown = sorted(set(untrusted) - set(TRUSTED_TYPES) - set(LEGACY_TYPES))
    if unknown:
        raise InputError(f"{p} contains types outside the legacy surrogate allow-list, refusing to load: {unknown}")
    return upgrade_legacy_model(sio.load(p, trusted=untrusted))


def upgrade_legacy_model(model: WearSurrogate, n_check: int = 400, rtol: float = 1e-12) -> WearSurrogate:
    """Replace the scikit-learn GPs of a loaded legacy model (``gp_``, ``gp_low_`` with the
    model's ``feature_mean_`` ... ``target_scale_``) by FittedGP built from their fitted
    attributes, in place. Checks (raises RuntimeError otherwise) that each FittedGP predicts
    what the sklearn object's ``predict`` gave (mean and standard deviation, to ``rtol`` of
    the largest) on its training points and ``n_check`` random points around them."""
    import numpy as np
    from threadpoolctl import threadpool_limits

    from surrogate.gp import FittedGP

    for gp_name, prefix in (("gp_", ""), ("gp_low_", "low_")):
        gp = getattr(model, gp_name, None)
        if gp is None or isinstance(gp, FittedGP):
            continue
        names = [f"{prefix}{k}" for k in ("feature_mean_", "feature_scale_", "target_mean_", "target_scale_")]
        if not all(hasattr(model, n) for n in names):
            raise InputError("this surrogate predates the stored target scaling; rebuild it with "
                             "'lifepredict surrogate build'")
        fmean, fscale, ymean, yscale = (getattr(model, n) for n in names)
        new = FittedGP.from_sklearn(gp, fmean, fscale, ymean, yscale)
        rng = np.random.default_rng(0)
        Xs = np.vstack([gp.X_train_, rng.normal(scale=1.2, size=(n_check, gp.X_train_.shape[1]))])
        Z = Xs * fscale + fmean  # raw features; both sides standardise them as the old model did
        with threadpool_limits(limits=1):  # both sides on one BLAS thread, as prediction runs
            m_ref, s_ref = gp.predict((Z - fmean) / fscale, return_std=True)
            m, s = new._predict(Z, True)
        m_ref, s_ref = m_ref * yscale + ymean, s_ref * yscale
        err = max(float(np.max(np.abs(m - m_ref))) / float(np.max(np.abs(m_ref))),
                  float(np.max(np.abs(s - s_ref))) / float(np.max(s_ref)))
        if not err <= rtol:
            raise RuntimeError(f"the converted {gp_name} predicts {err:.3g} away from the scikit-learn GP")
        setattr(model, gp_name, new)
        for n in names:
            delattr(model, n)
    return model


def convert_legacy_file(src, dst) -> Path:
    """Read a legacy surrogate file, convert its GPs to FittedGP (checked) and save ``dst``."""
    return save_model(load_legacy_model(src), dst)


# --------------------------------------------------------------------------- light reader
#: skops protocols whose node layout the light reader knows (skops 0.10 - 0.16 write 2).
_LIGHT_PROTOCOLS = (2,)
#: builtin types a TypeNode may name (dict key types) and JSON scalar classes.
_BUILTIN_TYPES = {"str": str, "int": int, "float": float, "bool": bool}
#: numpy array/scalar classes an NdArrayNode may carry.
_NUMPY_CLASSES = {"ndarray", "float64", "float32", "int64", "int32", "bool_"}


class _NotLight(Exception):
    """The file needs skops' general reader (unknown node, type, protocol, or not a skops zip)."""


def read_skops_light(path, trusted=None):
    """Read a skops file made of the node kinds a WearSurrogate uses, without importing skops.

    Raises ``_NotLight`` for anything else (the caller then uses ``skops.io``). ``trusted``: the
    object types allowed (default ``TRUSTED_TYPES``).
    """
    import io
    import json
    import zipfile

    allowed = frozenset(TRUSTED_TYPES if trusted is None else trusted)

    try:
        zf = zipfile.ZipFile(path, "r")
    except _zip_errors() as exc:
        raise _Damaged(str(exc)) from exc
    with zf:
        try:
            schema = json.loads(zf.read("schema.json"))
        except (KeyError, ValueError) as exc:
            raise _NotLight(str(exc)) from None
        except RecursionError:
            raise _Damaged("schema.json is nested deeper than Python's recursion limit") from None
        except _zip_errors() as exc:
            raise _Damaged(str(exc)) from exc
        protocol = schema.get("protocol") if isinstance(schema, dict) else None
        if isinstance(protocol, bool) or protocol not in _LIGHT_PROTOCOLS:
            raise _NotLight(f"protocol {protocol!r}")
        memo: dict = {}
        open_ids: set = set()   # ids of the nodes being built (the path from the root)

        def build(state):
            if not isinstance(state, dict) or "__loader__" not in state:
                raise _NotLight("malformed node")
            sid = state.get("__id__")
            if sid is not None and sid in memo:
                return memo[sid]
            if sid is not None:
                try:
                    if sid in open_ids:   # an object inside itself: skops writes no such file
                        raise _Damaged(f"node {sid!r} lies inside itself")
                except TypeError:         # an unhashable id
                    raise _NotLight(f"node id {sid!r}") from None
                open_ids.add(sid)
            try:
                obj = _construct(state, build, zf, io, allowed)
            finally:
                open_ids.discard(sid)
            if sid is not None:
                memo[sid] = obj
            return obj

        try:
            return build(schema)
        except (_NotLight, _Damaged):
            raise
        except RecursionError:
            raise _Damaged("the model's object tree is nested deeper than Python's recursion limit") from None
        except _zip_errors() as exc:
            # a member that does not inflate or fails its CRC: the file is damaged, and skops'
            # reader would only fail on it again (after a 1 s import)
            raise _Damaged(str(exc)) from exc
        except (KeyError, TypeError, ValueError, AttributeError) as exc:  # a malformed file: skops says why
            raise _NotLight(f"{type(exc).__name__}: {exc}") from None


def _construct(state, build, zf, io, allowed):
    # every node skops writes names its loader, module and class (skops' own reader needs them)
    loader, module, cls = state["__loader__"], state["__module__"], state["__class__"]
    if loader == "JsonNode":
        import json

        if (module, cls) != ("builtins", "str"):   # what skops writes for every JSON scalar
            raise _NotLight(f"JSON node of {module}.{cls}")
        return json.loads(state["content"])
    if loader in ("DictNode", "ListNode", "TupleNode"):
        want = {"DictNode": "dict", "ListNode": "list", "TupleNode": "tuple"}[loader]
        if (module, cls) != ("builtins", want):
            raise _NotLight(f"{loader} of {module}.{cls}")
        if loader == "DictNode":
            key_types = build(state["key_types"])
            items = state["content"].items()
            if len(key_types) != len(items):
                raise _NotLight("dict key types do not match its keys")
            return {k_type(k): build(v) for k_type, (k, v) in zip(key_types, items)}
        items = [build(v) for v in state["content"]]
        return items if loader == "ListNode" else tuple(items)
    if loader == "TypeNode":
        if module != "builtins" or cls not in _BUILTIN_TYPES:
            raise _NotLight(f"type {module}.{cls}")
        return _BUILTIN_TYPES[cls]
    if loader == "NdArrayNode":
        import numpy as np

        if state.get("type") != "numpy" or module != "numpy" or cls not in _NUMPY_CLASSES:
            raise _NotLight(f"array node {module}.{cls} ({state.get('type')})")
        content = _load_npy(np, io.BytesIO(zf.read(state["file"])))
        return content if cls == "ndarray" else getattr(np, cls)(content)
    if loader == "RandomStateNode":
        import numpy as np

        if (module, cls) != ("numpy.random.mtrand", "RandomState"):
            raise _NotLight(f"random state {module}.{cls}")
        rs = np.random.RandomState()
        rs.set_state(build(state["content"]))
        return rs
    if loader == "ObjectNode":
        if f"{module}.{cls}" not in allowed:
            raise _NotLight(f"object {module}.{cls}")  # skops' path names it in the refusal
        import importlib

        klass = getattr(importlib.import_module(module), cls)
        instance = klass.__new__(klass)
        content = state.get("content")
        if content is not None:
            attrs = build(content)
            if attrs is not None:
                if hasattr(instance, "__setstate__"):
                    instance.__setstate__(attrs)
                else:
                    instance.__dict__.update(attrs)
        return instance
    raise _NotLight(f"node kind {loader}")


def _zip_errors() -> tuple:
    """What zipfile / zlib raise on a damaged archive or member: bad CRC or header (BadZipFile),
    truncation (EOFError, OSError), a stated zip version or compression it lacks
    (NotImplementedError), an encrypted member (RuntimeError), a bad deflate stream (zlib.error)."""
    import zipfile
    import zlib

    return (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, OSError, NotImplementedError, RuntimeError, zlib.error)


def _load_npy(np, buf):
    """``np.load`` of one member, after checking that the shape its header states fits in the
    member's bytes: a damaged header must not make numpy allocate terabytes before it notices
    that the data are missing. Any failure of numpy's header parser (it raises ValueError,
    SyntaxError, tokenize.TokenError, TypeError, ... on damaged bytes) means a damaged member."""
    fmt = np.lib.format
    try:
        version = fmt.read_magic(buf)
        shape, _fortran, dtype = (fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0)(buf)
        need = dtype.itemsize * int(np.prod(shape, dtype=object))
    except Exception as exc:  # noqa: BLE001 - see the docstring
        raise _Damaged(f"array member header: {type(exc).__name__}: {exc}") from None
    have = len(buf.getbuffer()) - buf.tell()
    if need > have:
        raise _Damaged(f"array member states shape {shape} ({need} bytes) but holds {have} bytes")
    buf.seek(0)
    try:
        return np.load(buf, allow_pickle=False)
    except Exception as exc:  # noqa: BLE001 - an object dtype (pickle refused) or bytes numpy cannot read
        raise _Damaged(f"array member: {type(exc).__name__}: {exc}") from None
