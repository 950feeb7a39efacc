"""The wide design space of the gear wear surrogate (issue 22 item 1): the micro-gears users bring.

Besides the narrow space's groups (``surrogate.gear_doe``), a point of the wide space carries the
pressure angle alpha (14.5-25 deg), two materials (E1/E2 = ``e_ratio`` 0.1-10 and each Poisson's
ratio; ``nu_ratio`` = nu1/nu2), profile shifts over an absolute range (-0.5..0.8) from the undercut
limit 1 - z sin^2(alpha)/2 at the point's pressure angle up, z1 10-80, ratio 0.5-6 external (a gear
smaller than its pinion: a planetary sun larger than its planets) and 1.5-8 internal, and the
allowable wear over the load group H_max / Pi_P (~ wear over tooth deflection) sampled log-uniformly
over 10..10^4: through the regime where wear is comparable with the deflection, where the FE departs
from the fast model. Transverse contact ratios within ``contact_ratio_gap`` = 0.025 of 2 are left out
(``surrogate.gear_doe.contact_ratio_violation``): there the FE life departed from the fast model's by
-16 % .. +21 % on held-out physical draws, against <= 5.8 % everywhere else. Friction: the training runs
are frictionless; the tooth friction enters the life through the torque balance of the pairs' normal
loads, in the fast model as in the FE (``lifepredict.gears.contact.friction_torque_factor``), so the
learned FE correction carries over, and a build admits friction up to what a held-out draw of FE runs
with friction scored (``GearDesignSpace.friction``; ``build-gear --friction-max 0.8 --friction-seed S``).

The wide space's sampler and envelope (``latin_design_wide``, ``wide_violations``, ``shift_range``) are in
``surrogate.gear_doe`` beside the narrow one's; this module names the space. The geometry checks of a
point (``lifepredict.gears.surrogate_doe.validity``: the report's own) are above this layer and
``valid_design`` applies them and these ranges.

Layer: ``surrogate`` (imports surrogate.gear_doe).
"""
from __future__ import annotations

from surrogate.gear_doe import (WIDE_COLUMNS, GearDesignSpace, latin_design_wide, shift_range,  # noqa: F401
                                wide_violations)

#: issue 22 item 1. load_group: the lowest and highest P'/(Ec m) the wear-over-load range reaches with
#: wear_group 0.01-0.2 (h/m of a micro-gear's allowable wear: 1 um on m 0.1 to 0.2 m), so that the two are
#: sampled independently; nu 0.2-0.4 (ceramics to polymers); freq_ratio 0.2-5 (a pair, a sun of up to 5
#: planets, a ring of up to 5). Both gears have at least z1[0] teeth.
WIDE_SPACE = GearDesignSpace(load_group=(1e-6, 2e-2), wear_group=(0.01, 0.2), z1=(10, 80), ratio=(0.5, 6.0),
                             ratio_internal=(1.5, 8.0), freq_ratio=(0.2, 5.0), nu=(0.2, 0.4), internal=0.5,
                             pressure_angle_deg=(14.5, 25.0), e_ratio=(0.1, 10.0), two_materials=0.5,
                             shift=(-0.5, 0.8), wear_over_load=(10.0, 1e4), contact_ratio_gap=0.025)
#: the named spaces (``surrogate build-gear --space``)
SPACES = {"wide": WIDE_SPACE}


