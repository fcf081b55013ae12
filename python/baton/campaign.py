"""Campaigns as `baton campaign` runs them: the protocol, the skill's parameters, the rows and the
summary (the same trials.csv and summary.json as the CLI for the same options)."""

from dataclasses import dataclass

from . import _baton


@dataclass
class CampaignResult:
    """A campaign's identity (CampaignInfo), its rows (TrialRow, index order) and summary."""

    info: object
    rows: list
    summary: object


def setup(protocol="paper28", n=None, seed=1, parameters=None, shard=None, bidirectional=False,
          linear=False, jobs=1, params="", world=None):
    """What `baton campaign` sets up before running: the sim.Protocol, the sim.CampaignOptions and
    the sim.CampaignInfo (summary.json's identity; `params` is its parameter-file entry). world:
    None (the protocol's own: a file's `world:`, else kinematic), a sim.WorldKind or its name
    ("kinematic", "mujoco"), as `--world`."""
    sim = _baton.sim
    handover = _baton.handover
    n_given = n is not None
    generated = protocol in ("random", "workspace")
    prot = sim.make_protocol(protocol, n if n_given else 100, seed)
    if n_given and not generated:
        prot.truncate(n)
    if world is not None:
        prot.set_world(world)
    if parameters is None:
        parameters = handover.Parameters()
        parameters.robot_to_human = False
    if linear:
        paper = handover.ReachingParameters.paper()
        parameters.reaching.profile = paper.profile
        parameters.reaching.weight_axis_rotation = paper.weight_axis_rotation
        parameters.reaching.approach_cone = paper.approach_cone
        parameters.reaching.standoff = paper.standoff
    if bidirectional:
        parameters.robot_to_human = True
    if parameters.robot_to_human:
        prot.scale_duration(2.0)  # two handovers, as `baton campaign` without --duration
    if isinstance(shard, str):
        shard = sim.parse_shard(shard)
    options = sim.CampaignOptions(parameters=parameters, seed=seed, jobs=jobs,
                                  shard=shard if shard is not None else sim.Shard())
    info = sim.CampaignInfo()
    info.protocol = prot.name
    info.seed = seed
    info.offers = len(prot)
    if linear:
        info.reaching = "paper (linear)"
    elif parameters.reaching.profile == handover.Profile.linear:
        info.reaching = "linear"
    else:
        info.reaching = "minimum_jerk"
    info.bidirectional = parameters.robot_to_human
    info.params = params
    info.world = prot.world.name
    return prot, options, info


def campaign(model, protocol="paper28", n=None, seed=1, parameters=None, jobs=1, shard=None,
             bidirectional=False, linear=False, world=None):
    """Runs a campaign as `baton campaign --protocol PROTOCOL [--n N] --seed SEED --jobs JOBS
    [--shard K/N] [--bidirectional] [--linear] [--world WORLD]` does.

    protocol: "paper28", "random", "workspace" or a protocol file; n: the number of offers
    (generated protocols: default 100 as the CLI; fixed ones: the first n); parameters: a
    handover.Parameters, used as given (default: the defaults with robot_to_human off, as the
    CLI without --params); bidirectional turns robot_to_human on; shard: "K/N" or a sim.Shard;
    world: None (the protocol's), a sim.WorldKind or "kinematic"/"mujoco" (sim.has_mujoco says
    whether this baton has the physics world).
    """
    prot, options, info = setup(protocol, n, seed, parameters, shard, bidirectional, linear, jobs,
                                world=world)
    rows = _baton.sim.run_campaign(model, prot, options)
    return CampaignResult(info, rows, _baton.sim.summarize(info, rows))
