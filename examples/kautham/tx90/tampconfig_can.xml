<?xml version="1.0"?>
<!-- tampbt's own ktmpb configuration for the public Kautham problem
     demos/OMPL_geo_demos/TX90_IOC/OMPL_RRTConnect_TX90_gripper_TwoCan.xml (a Staubli TX90
     with a Robotiq-style gripper, a linkage of <mimic> joints, fixed on the IOC lab's
     iron table; its models are Inventor files, some named .wrl): the can moved from the
     far side of the transparent table to its edge nearer the arm. The can model stands
     on its y axis (the problem turns it a quarter about x), so the grasp is written in
     its frame accordingly; it reaches the can from the side, as the problem's own query
     does (a TX90 cannot reach over it from its base). Pass the Kautham checkout with - -search (docs/kautham.md,
     "Configurations of our own"). -->
<Config>
    <Problemfiles>
        <pddldomain name="ff-domains/table_domain.pddl"/>
        <pddlproblem name="ff-domains/can_nearer.pddl"/>
        <kautham name="OMPL_RRTConnect_TX90_gripper_TwoCan.xml"/>
        <directory name="/demos/OMPL_geo_demos/TX90_IOC/"/>
    </Problemfiles>
    <States>
        <Initial>
            <Object name="CAN" kthname="can">-0.35 1.18 0.56 1 0 0 1.5707963268</Object>
            <Robot name="TX90" controlfile="controls/TX90_6dof_robotniq.cntr">0.373 0.359 0.969 0.332 0.6 0.837 0.0</Robot>
        </Initial>
    </States>
    <Actions>
        <Pick robot="TX90" object="CAN" region="FAR">
            <Rob>0</Rob>
            <Obj>can</Obj>
            <Link>6</Link> <!-- link_6; the pads are 0.137 m along its z -->
            <Cont>controls/TX90_6dof_robotniq.cntr</Cont>
            <!-- from the side facing the arm, as the problem's own query goes (its goal
                 stands the hand there, 10 cm short), the pads 1 cm above the can's middle.
                 In the can's frame: its axis is y, its middle 6.5 cm along -z from its
                 origin; the hand's z (its approach) is the can's -z. -->
            <Grasptransf grasp="side">0 0.009 0.202 1 0 0 0</Grasptransf>
        </Pick>
        <Place robot="TX90" object="CAN" region="NEAR">
            <Rob>0</Rob>
            <Obj>can</Obj>
            <Cont>controls/TX90_6dof_robotniq.cntr</Cont>
            <Poseregion>-0.34 -0.24 1.02 1.1 0.56 1 0 0 1.5707963268</Poseregion>
        </Place>
    </Actions>
</Config>
