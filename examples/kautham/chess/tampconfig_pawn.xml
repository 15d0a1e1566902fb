<?xml version="1.0"?>
<!-- tampbt's own ktmpb configuration for the public Kautham problem
     demos/OMPL_geo_demos/chess/OMPL_RRTconnect_chess_ur3_gripper_1_flat.xml (a UR3 with a
     Robotiq-style gripper fixed beside a flat chessboard). <Initial> sets the black pawn
     b1 on the empty square (x 0.025, y 0.175), 1 cm above the board as Kautham, without
     gravity, allows; the task moves it one square towards the robot, then folds the arm up with
     ktmpb's own action Retractarm. Pass the Kautham checkout with
     - -search (docs/kautham.md, "Configurations of our own"). -->
<Config>
    <Problemfiles>
        <pddldomain name="ff-domains/chess_domain.pddl"/>
        <pddlproblem name="ff-domains/pawn_forward.pddl"/>
        <kautham name="OMPL_RRTconnect_chess_ur3_gripper_1_flat.xml"/>
        <directory name="/demos/OMPL_geo_demos/chess/"/>
    </Problemfiles>
    <States>
        <Initial>
            <Object name="PAWNB1" kthname="pawnB1">0.025 0.175 0.03 0 0 1 -1.570796327</Object>
            <Robot name="UR3" controlfile="controls/ur3_robotniq_1.cntr">0.5 0.5 0.5 0.5 0.5 0.5 0.5</Robot>
        </Initial>
    </States>
    <Actions>
        <Pick robot="UR3" object="PAWNB1" region="SQ51">
            <Rob>0</Rob>
            <Obj>pawnB1</Obj>
            <Link>8</Link> <!-- tool0; the pads are 0.137 m along its z: they hold the pawn 1.8 cm above its centre, clear of the board -->
            <Cont>controls/ur3_robotniq_1.cntr</Cont>
            <Grasptransf grasp="top">0 0 0.155 1 0 0 0</Grasptransf>
            <Grasptransf grasp="top_turned">0 0 0.155 0.7071068 0.7071068 0 0</Grasptransf>
        </Pick>
        <Place robot="UR3" object="PAWNB1" region="SQ61">
            <Rob>0</Rob>
            <Obj>pawnB1</Obj>
            <Cont>controls/ur3_robotniq_1.cntr</Cont>
            <Poseregion>0.065 0.085 0.165 0.185 0.02 0 0 1 -1.570796327</Poseregion>
        </Place>
        <!-- one of ktmpb's own actions (its RETRACTARM module): from the work pose
             (the arm stretched out, every joint at 0) to the rest pose (shoulder and
             wrist 1 at -90 degrees: the arm upright) -->
        <Retractarm robot="UR3" pose_from="WORK" pose_to="REST">
            <Rob>0</Rob>
            <Cont>controls/ur3_robotniq_1.cntr</Cont>
            <InitControls>0.5 0.5 0.5 0.5 0.5 0.5 0</InitControls>
            <GoalControls>0.5 0.25 0.5 0.25 0.5 0.5 0</GoalControls>
        </Retractarm>
    </Actions>
</Config>
