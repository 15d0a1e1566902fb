"""tampbt: task and motion planning that generates BehaviorTree.CPP v4 trees and runs them.

Pipeline stages, one package each (data flows one way):
``task`` (PDDL, planners, validation) -> ``geometry`` (scene, collision world, IK) ->
``motion`` (OMPL, trajectories) -> ``tamp`` (interfacing layer, manager) -> ``generate``
(BT XML) -> ``bt`` (engine) -> ``execution`` + ``robot`` (run time, replanning).
"""

__version__ = "0.1.0"
