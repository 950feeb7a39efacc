"""``lifepredict surrogate export-runs`` and ``build-gear --runs-from``: finished sweep runs carried between
machines as one zip (``surrogate.run_archive``).

export-runs  writes every finished run of a build's --work directory (FE and Winkler, one parquet each,
             keyed by the content digest of its inputs and of the FE code) into one zip, with a
             MANIFEST.json of the FE code digest and the library versions that made them;
--runs-from  (build-gear) writes the runs of such a zip that --work lacks before the build starts, so the
             build runs only the rest: a rebuild on a new machine resumes where the archive ends. When the
             archive's FE runs were made by other FE code or libraries it says so, naming the versions to
             install for them to be reused.
"""
from __future__ import annotations

from lifepredict.cli.common import add_json_flag, emit, guarded, progress


def register_verbs(verbs) -> None:
    e = verbs.add_parser("export-runs", help="write a build's finished runs (--work) into one zip for "
                                             "build-gear --runs-from elsewhere",
                         description=__doc__)
    e.add_argument("--work", required=True, metavar="DIR", help="the --work directory of build-gear")
    e.add_argument("--out", required=True, metavar="ZIP", help="archive to write (replaced atomically)")
    add_json_flag(e)
    e.set_defaults(func=guarded(_export))


def add_runs_from(parser) -> None:
    parser.add_argument("--runs-from", default=None, metavar="ZIP", action="append",
                        help="first write the finished runs of this archive (lifepredict surrogate export-runs) that "
                             "--work lacks; the build then runs only the rest (repeat it for several archives)")


def import_into_work(args) -> None:
    """``build-gear --runs-from``: the archive's runs that --work lacks, written before the build."""
    if getattr(args, "runs_from", None) is None:
        return
    from lifepredict.gears.surrogate_doe import run_manifest
    from surrogate.run_archive import import_runs, manifest_mismatch, read_manifest

    archives = [args.runs_from] if isinstance(args.runs_from, str) else args.runs_from
    for archive in archives:
        recorded = read_manifest(archive)       # a broken manifest is refused before anything is written
        written, present = import_runs(archive, args.work)
        progress(f"surrogate build-gear: {written} runs written from {archive} ({present} already in {args.work})")
        why = manifest_mismatch(recorded, run_manifest())
        if why:
            progress(f"surrogate build-gear: warning: {archive}: {why}")


def _export(args) -> int:
    from lifepredict.gears.surrogate_doe import run_manifest
    from surrogate.run_archive import export_runs

    manifest = run_manifest()
    n = export_runs(args.work, args.out, manifest=manifest)
    emit(args, {"archive": str(args.out), "runs": n, "fe_code_digest": manifest["fe_code_digest"]},
         f"{n} finished runs of {args.work} written to {args.out} (FE code {manifest['fe_code_digest']})")
    return 0
