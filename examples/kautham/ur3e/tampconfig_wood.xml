<?xml version="1.0"?>
<!-- tampbt's own ktmpb configuration for the public Kautham problem
     demos/OMPL_geo_demos/UR3e/ur3e_fib_upc.xml (a UR3e with an OnRobot RG6 gripper, whose
     fingers are a linkage of <mimic> joints, fixed on a desk of the FIB-UPC lab): the wood
     piece moved from where the problem puts it (0.5 cm above the desk: Kautham has no
     gravity) to a spot nearer the arm. Pick and place are planned by IK. Pass the Kautham checkout with - -search
     (docs/kautham.md, "Configurations of our own"). -->
<Config>
    <Problemfiles>
        <pddldomain name="ff-domains/desk_domain.pddl"/>
        <pddlproblem name="ff-domains/wood_piece.pddl"/>
        <kautham name="ur3e_fib_upc.xml"/>
        <directory name="/demos/OMPL_geo_demos/UR3e/"/>
    </Problemfiles>
    <States>
        <Initial>
            <Object name="WOOD" kthname="wood_piece">0.4 -0.45 0.76 0 0 1 1.570796</Object>
            <Robot name="UR3E" controlfile="controls/ur3e_robot.cntr">0.500 0.375 0.500 0.375 0.500 0.500 0.20</Robot>
        </Initial>
    </States>
    <Actions>
        <Pick robot="UR3E" object="WOOD" region="FAR">
            <Rob>0</Rob>
            <Obj>wood_piece</Obj>
            <Link>7</Link> <!-- rg6_gripper_base_link. The RG6 tips swing down 5 cm as they close:
                 they meet the piece 0.2-0.28 m along its z, so 0.27 keeps them off the desk -->
            <Cont>controls/ur3e_robot.cntr</Cont>
            <Grasptransf grasp="top">0 0 0.27 1 0 0 0</Grasptransf>
            <Grasptransf grasp="top_turned">0 0 0.27 0.7071068 0.7071068 0 0</Grasptransf>
        </Pick>
        <Place robot="UR3E" object="WOOD" region="NEAR">
            <Rob>0</Rob>
            <Obj>wood_piece</Obj>
            <Cont>controls/ur3e_robot.cntr</Cont>
            <Poseregion>0.25 0.35 -0.55 -0.45 0.76 0 0 1 1.570796</Poseregion>
        </Place>
    </Actions>
</Config>
