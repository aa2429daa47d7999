r"""The adaptive-heuristic-critic learner of Gu & Hu (2002): an optimiser over actors, a TD critic.

Procedure (section IV of the paper), one *generation* at a time
(:mod:`~fuzzy_agent.learner.procedure`):

1. The optimiser (``optimizer``: the paper's GA or CMA-ES, :mod:`fuzzy_agent.optimizers`)
   proposes ``population`` actors: gene vectors of a *template* actor (default: the
   handcrafted one), whose rule table, output singletons and set counts stay fixed.
   GA generation 0 is random valid actors (``init="random"``), or the handcrafted actor
   (``"handcrafted"``) or an actor JSON file (a path) plus mutated copies of it; the
   critic starts as :func:`~fuzzy_agent.handcrafted.handcrafted_critic`.
2. Every individual runs ``trials`` trials of ``AiboApproachBall-v0``, or of its
   kinematic twin with ``env_id="AiboApproachBallKinematic-v0"``
   (:mod:`~fuzzy_agent.learner.trials`: the episode ends at the ball, a fall or the
   time limit; the critic learns from the paper's reward :math:`d / 5280`) while a copy
   of the critic learns by TD(:math:`\lambda`) (:mod:`fuzzy_agent.td`). The actor is
   deterministic; exploration comes from the optimiser only.
3. Fitness (``fitness``), aggregated over all the individual's trials:

   - ``"td"`` (the paper's :math:`f = 1/\varepsilon`):
     :math:`f = 1 / (\overline{|\varepsilon|} + 10^{-3})`, the mean absolute TD
     error over every step of the trials; always positive and finite.
   - ``"return"``: the mean over trials of the discounted return of the env's reward
     with an absorbing goal (``episode_ending="absorbing"``), :math:`G =
     \sum_{t=0}^{T-1} \gamma_f^t r_t` with :math:`\gamma_f` =
     :data:`~fuzzy_agent.learner.config.RETURN_FITNESS_GAMMA`, where the step that
     reaches the ball pays :math:`r_{T-1} / (1 - \gamma_f)`: reaching the ball, and
     reaching it early, always pays more than hovering near it. Always :math:`\ge 0`.
     Its goal term grows with the final ball size, so it also pays for a bigger last
     frame, not only for speed.
   - ``"commands"`` (speed-true): :math:`f = -\bar C`, minus the mean commands to the
     ball over the trials, a failed trial (fall or time limit) counted as
     :data:`~fuzzy_agent.learner.config.MAX_TRIAL_COMMANDS`
     (:attr:`~fuzzy_agent.learner.trials.IndividualResult.mean_commands`); negative, so
     it needs ``selection`` "rank" or "tournament" with the GA.

4. The critic is merged deterministically: every individual of a generation
   starts from the same critic snapshot and learns its own copy; afterwards
   the snapshot moves by the mean of the individuals' consequent changes, in
   individual order. So results do not depend on ``workers``.
5. The optimiser is told the fitness and proposes the next generation.

It stops after ``generations`` generations, when the next generation could exceed
``budget_steps`` env steps in the worst case (``population * trials * 200`` commands;
so the steps used never exceed the budget), or after ``patience`` generations without
a new best fitness.

**Seeds** (:mod:`~fuzzy_agent.learner.trials`): everything random derives from
``seed``; same config, same result, bit for bit, whatever ``workers``; a resumed run
(:mod:`~fuzzy_agent.learner.checkpoint`) ends exactly like an uninterrupted one (the
wall time aside). Training env seeds are below ``aibo_common.spec.EVAL_SEED_BASE``.

**Best controller**: :mod:`~fuzzy_agent.learner.archive` (no extra env steps); with
``final_candidates`` > 0 the top archived individuals are then re-evaluated on
``validation_episodes`` fresh training seeds and the best one is kept
(:func:`~fuzzy_agent.learner.procedure.validate`).

**Encoding** (``encoding``, :mod:`fuzzy_agent.encodings`): the paper's 24 quadruple
genes, or only the free breakpoints (``"free"``, optionally with ``log_ball_size``).

**Run directory**: ``config.json``, ``log.csv`` (one row per generation, see
:data:`LOG_FIELDS`), ``checkpoint.json`` (written atomically every generation),
``actor.json`` (best controller, :mod:`fuzzy_agent.io`), ``initial_actor.json`` (best
of generation 0), ``critic.json`` (final critic), ``result.json`` and the plots
``learning_curves.png`` and ``membership_comparison.png``.

**Pre-training** (:mod:`~fuzzy_agent.learner.pretrain`,
:func:`train_with_pretraining`): a run on the twin first, then one on MuJoCo that starts
from its best actor; the two envs' steps are reported apart.

Modules: :mod:`~fuzzy_agent.learner.config` (:class:`LearnerConfig`),
:mod:`~fuzzy_agent.learner.trials`, :mod:`~fuzzy_agent.learner.archive`,
:mod:`~fuzzy_agent.learner.checkpoint`, :mod:`~fuzzy_agent.learner.procedure`
(:func:`train`), :mod:`~fuzzy_agent.learner.pretrain`.
"""

from fuzzy_agent.handcrafted import handcrafted_critic
from fuzzy_agent.learner.archive import Archive, Champion
from fuzzy_agent.learner.checkpoint import (
    ADDED_FIELDS,
    CHECKPOINT_FORMAT,
    CHECKPOINT_VERSION,
    LOG_FIELDS,
    RESUMABLE_FIELDS,
    CheckpointError,
    TrainingState,
    UnverifiedCheckpointWarning,
    load_checkpoint,
)
from fuzzy_agent.learner.config import (
    FITNESS_KINDS,
    INIT_KINDS,
    MAX_TRIAL_COMMANDS,
    OPTIMIZER_KINDS,
    PAPER_SETTINGS,
    RETURN_FITNESS_GAMMA,
    TD_FITNESS_EPSILON,
    TRAINING_ENV_IDS,
    TRAINING_SEED_LIMIT,
    FitnessKind,
    LearnerConfig,
    OptimizerKind,
)
from fuzzy_agent.learner.pretrain import PRETRAIN_DIR, PretrainedOutcome, train_with_pretraining
from fuzzy_agent.learner.procedure import (
    TrainResult,
    initial_population,
    load_result,
    make_optimizer,
    train,
)
from fuzzy_agent.learner.trials import IndividualResult, trial_seeds
from fuzzy_agent.policy import as_policy, load_policy

__all__ = [
    "ADDED_FIELDS",
    "CHECKPOINT_FORMAT",
    "CHECKPOINT_VERSION",
    "FITNESS_KINDS",
    "INIT_KINDS",
    "LOG_FIELDS",
    "MAX_TRIAL_COMMANDS",
    "OPTIMIZER_KINDS",
    "PRETRAIN_DIR",
    "RESUMABLE_FIELDS",
    "RETURN_FITNESS_GAMMA",
    "TD_FITNESS_EPSILON",
    "TRAINING_ENV_IDS",
    "TRAINING_SEED_LIMIT",
    "Archive",
    "Champion",
    "CheckpointError",
    "FitnessKind",
    "IndividualResult",
    "LearnerConfig",
    "PAPER_SETTINGS",
    "OptimizerKind",
    "PretrainedOutcome",
    "TrainResult",
    "TrainingState",
    "UnverifiedCheckpointWarning",
    "as_policy",
    "handcrafted_critic",
    "initial_population",
    "load_checkpoint",
    "load_result",
    "load_policy",
    "make_optimizer",
    "train",
    "train_with_pretraining",
    "trial_seeds",
]
