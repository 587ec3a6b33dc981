<?xml version="1.0"?>
<!-- Search, Approach and Grasp (paper, Sec. III), in the BehaviorTree.CPP v4 format: it opens in Groot2 (load
     the node palette from `sag tree` with its nodes option). The nodes are in src/robot/behavior/sag_*_nodes.cpp; {key} ports read the
     sag.* keys of the scenario (stop_depth_m, lost_after_s, confirm_frames, attempts). Every <BehaviorTree>
     below can run on its own: setting behaviour.main_tree=Search runs only the Search. -->
<root BTCPP_format="4" main_tree_to_execute="SAG">

  <BehaviorTree ID="SAG">
    <!-- An object knocked over (seen lying on its side) ends the run, unless the grasp can take it lying: across
         its axis, which the depth detector gives (sag.grasp.lying, vision.detector=depth). -->
    <ReactiveSequence name="SAG">
      <ObjectUpright name="NotKnockedOver" frames="10"/>
      <!-- A lost object, a grasp that closes on nothing or a grip lost while lifting or holding sends the tree
           back here: search (locally first), approach and grasp again. -->
      <RetryUntilSuccessful name="Attempts" num_attempts="{attempts}">
        <Sequence name="SearchApproachGrasp">
          <SubTree ID="FindAndApproach" name="FindAndApproach" _autoremap="true"/>
          <SubTree ID="Grasp" name="Grasp" _autoremap="true"/>
          <Fallback name="HoldOrRelease">
            <ReactiveSequence name="Hold">
              <ObjectInGripper/>
              <HoldObject duration_s="2.0"/>
            </ReactiveSequence>
            <ForceFailure>
              <ReleaseAndBackOff name="GripLost" event="grip_lost"/>
            </ForceFailure>
          </Fallback>
        </Sequence>
      </RetryUntilSuccessful>
    </ReactiveSequence>
  </BehaviorTree>

  <BehaviorTree ID="FindAndApproach">
    <Sequence name="FindThenApproach">
      <SubTree ID="Search" name="Search" _autoremap="true"/>
      <SubTree ID="Approach" name="Approach" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>

  <!-- Sec. III-A: the arm's search path, then a half turn of the base and again. Ends as soon as a detection
       is confirmed; an object seen before is looked for where it was last seen first. Beyond the paper (issue 27):
       when both halves were scanned in vain, the robot walks to where it sees most of what its map has not seen
       (behind a wall or a tall box) and scans again there, up to twice. -->
  <BehaviorTree ID="Search">
    <Fallback name="FindObject">
      <ObjectConfirmed frames="{confirm_frames}"/>
      <ReactiveFallback name="LocalSearch">
        <ObjectConfirmed frames="{confirm_frames}"/>
        <LookAtLastSeen sweep_deg="35"/>
      </ReactiveFallback>
      <ReactiveFallback name="FullSearch">
        <ObjectConfirmed frames="{confirm_frames}"/>
        <RetryUntilSuccessful name="Turns" num_attempts="2">
          <Sequence name="ScanThenTurn">
            <ArmToSearchHome/>
            <WristCircle name="ToA" to="A"/>
            <EndEffectorScan name="ScanA" side="A"/>
            <WristCircle name="ToB" to="B"/>
            <EndEffectorScan name="ScanB" side="B"/>
            <WristCircle name="ToFront" to="front"/>
            <TurnBase angle_deg="180"/>
            <AlwaysFailure name="SearchAgain"/>
          </Sequence>
        </RetryUntilSuccessful>
      </ReactiveFallback>
      <ReactiveFallback name="Explore">
        <ObjectConfirmed frames="{confirm_frames}"/>
        <RetryUntilSuccessful name="Vantages" num_attempts="2">
          <Sequence name="WalkThenScan">
            <WalkToVantage timeout_s="60"/>
            <WristCircle name="ToA" to="A"/>
            <EndEffectorScan name="ScanA" side="A"/>
            <WristCircle name="ToB" to="B"/>
            <EndEffectorScan name="ScanB" side="B"/>
            <WristCircle name="ToFront" to="front"/>
            <AlwaysFailure name="LookElsewhere"/>
          </Sequence>
        </RetryUntilSuccessful>
      </ReactiveFallback>
    </Fallback>
  </BehaviorTree>

  <!-- Sec. III-B: align with the object while the wrist servoes (the wrist to the crossing of the search circle
       with the line to the object, then the base turning to face it), then walk to stop_depth_m. Beyond the paper
       (issue 27): when the way is blocked, FollowPath first walks the robot's own path round what stands in it
       (the object may be hidden behind it meanwhile), then the walk goes on straight, as the paper's; on an open
       floor FollowPath ends at once. An object the map says is behind an obstacle is waited for, occluded_s: longer
       while aligning (the arm's move to the crossing, 10 s and more, runs on the last sighting, and the base turning
       in place does not get round what hides the object). -->
  <BehaviorTree ID="Approach">
    <Sequence name="ApproachSeen">
      <WaitForObject timeout_s="3"/>
      <ReactiveSequence name="AlignWhileInSight">
        <ObjectInSight lost_after_s="{lost_after_s}" occluded_s="20"/>
        <Sequence name="Align">
          <WristToCrossing timeout_s="60"/>
          <TurnToObject crossing="{crossing}" timeout_s="60"/>
        </Sequence>
      </ReactiveSequence>
      <FollowPath timeout_s="90" lost_s="8"/>
      <WaitForObject name="SeenAfterPath" timeout_s="3"/>
      <ReactiveSequence name="ApproachWhileInSight">
        <ObjectInSight lost_after_s="{lost_after_s}" occluded_s="6"/>
        <Sequence name="FaceAndWalk">
          <TurnToObject crossing="{crossing}" timeout_s="60"/>
          <WalkToObject crossing="{crossing}" stop_depth_m="{stop_depth_m}" timeout_s="60"/>
        </Sequence>
      </ReactiveSequence>
    </Sequence>
  </BehaviorTree>
  <!-- Sec. III-C: the servoed walk, then the open-loop grasp from the 3-D position: estimate it, place the base,
       stop the trot, settle, lean (eq. 11), reach, descend, close. A grasp on nothing re-opens, backs off and
       fails (the SAG tree then tries again). -->
  <BehaviorTree ID="Grasp">
    <Sequence name="GraspSequence">
      <WaitForObject timeout_s="3"/>
      <ReactiveSequence name="WalkWhileServoing">
        <ObjectInSight lost_after_s="{lost_after_s}"/>
        <WalkIntoReach timeout_s="40"/>
      </ReactiveSequence>
      <Sequence name="GraspObject">
        <EstimateObject object="{object}" axis="{axis}"/>
        <PlaceBase object="{object}"/>
        <StopTrot/>
        <Settle/>
        <LeanTrunk object="{object}" axis="{axis}" object_hf="{object_hf}"/>
        <ReachPreGrasp object_hf="{object_hf}" axis="{axis}" yaw="{grasp_yaw}"/>
        <DescendToGrasp object_hf="{object_hf}" axis="{axis}" yaw="{grasp_yaw}"/>
        <CloseGripper/>
      </Sequence>
      <Fallback name="CheckGrasp">
        <ObjectInGripper/>
        <ForceFailure>
          <ReleaseAndBackOff/>
        </ForceFailure>
      </Fallback>
      <Fallback name="LiftHolding">
        <ReactiveSequence name="LiftWhileHeld">
          <ObjectInGripper/>
          <LiftObject/>
        </ReactiveSequence>
        <ForceFailure>
          <ReleaseAndBackOff name="SlippedInLift" event="grip_lost"/>
        </ForceFailure>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>
