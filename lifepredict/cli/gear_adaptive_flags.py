"""The flags of ``lifepredict surrogate build-gear --adaptive`` (``lifepredict.gears.surrogate_adaptive``), on the
build-gear parser of ``lifepredict.cli.surrogate_cmd``: what each does and its default, in one place."""
from __future__ import annotations


def add_adaptive_flags(parser) -> None:
    """Add the ``--adaptive`` flags to the build-gear parser (checked in ``surrogate_cmd._build_gear_adaptive``)."""
    add = parser.add_argument
    add("--adaptive", action="store_true",
        help="seeded adaptive design: a start block of --fe-cases, held-out runs drawn uniformly in the "
             "physical parameters (--holdout-cases per regime), then --batch runs where the band is "
             "widest until the held-out targets hold in every regime or --budget runs are spent")
    add("--budget", type=int, default=80, metavar="N", help="--adaptive: most FE training runs (80)")
    add("--batch", type=int, default=8, metavar="N", help="--adaptive: FE runs added per round (8)")
    add("--pool", type=int, default=160, metavar="N",
        help="--adaptive: seeded candidate points per round the batch is picked from (160)")
    add("--report-seed", type=int, default=None, metavar="S",
        help="--adaptive: seed of a second held-out draw (same quota) that only the final model is scored "
             "on and the card reports; the stop rule then reads only the --holdout-seeds draw")
    add("--band-target", type=float, default=None, metavar="F",
        help="--adaptive: stop only when also the widest calibrated band half-width (log life) over the "
             "round's candidates is at most F, e.g. 0.10 (the max-error target)")
    add("--friction-max", type=float, default=0.0, metavar="MU",
        help="--adaptive: admit tooth friction 0..MU (default 0: frictionless scenes only). The training "
             "runs stay frictionless (friction enters through the fast model's torque balance); a held-out "
             "draw with friction uniform over 0..MU (--friction-seed) scores it: the card's friction_holdout")
    add("--friction-seed", type=int, default=None, metavar="S",
        help="--adaptive: seed of the held-out draw with friction (needed with --friction-max)")
    add("--fe-noise", type=float, default=None, metavar="SD",
        help="--adaptive: the FE life's own scatter (standard deviation of log life) the correction may not "
             "fit closer than (default 0.005: the converged FE's change from 12 to 24 positions)")
    add("--shrinkage", choices=("loo", "none"), default="loo",
        help="--adaptive: weight the FE correction by what predicts the left-out runs best (loo, the "
             "default: 0 switches it off where it does not carry over) or apply it in full (none)")
    add("--pick", choices=("band", "mixed"), default="band",
        help="--adaptive: pick each round's batch by the widest band (band, the default) or half so and half "
             "beside the training runs of the largest leave-one-run-out error (mixed)")
    add("--band-narrow", action="store_true",
        help="--adaptive: the band's calibration factor may fall below 1 where the GP's sd is pessimistic "
             "(the narrowest band covering 90 %% of the left-out runs); default: never below the GP's own")
    add("--transient", action="store_true",
        help="--adaptive: the low fidelity is the fast model shortened by the transient of the elastic "
             "sharing (while the wear is comparable with the tooth deflection); default: the fast model")
    add("--transient-fit", choices=("lstsq", "huber"), default="lstsq",
        help="--adaptive --transient: fit the transient's coefficients by least squares (lstsq, the default) "
             "or by Huber's loss (huber: rows the transient cannot explain weigh less)")
    add("--keep-rounds", default=None, metavar="DIR",
        help="--adaptive: save every round's model in DIR (round-K.skops) as it is fitted")
