(define (problem blueprint-problem)
  (:domain blueprint)
  (:objects
    leg_0 - leg
    leg_0_hole - attachmentspot
    leg_1 - leg
    leg_1_hole - attachmentspot
    leg_2 - leg
    leg_2_hole - attachmentspot
    leg_3 - leg
    leg_3_hole - attachmentspot
    robot_0 - robot
    robot_0_arm - robot_arm
    robot_1 - robot
    robot_1_arm - robot_arm)
  (:init
    (grp_hole table_top table_top_hole_0)
    (grp_hole table_top table_top_hole_1)
    (grp_hole table_top table_top_hole_2)
    (grp_hole table_top table_top_hole_3)
    (sub_hole leg_0 leg_0_hole)
    (sub_hole leg_1 leg_1_hole)
    (sub_hole leg_2 leg_2_hole)
    (sub_hole leg_3 leg_3_hole)
    (subof_arm_robot robot_0_arm)
    (subof_arm_robot robot_1_arm)
    (upside_down table_top)
    (attached_to table_top_hole_0 abpl_none)
    (attached_to table_top_hole_1 abpl_none)
    (attached_to table_top_hole_2 abpl_none)
    (attached_to table_top_hole_3 abpl_none)
    (holding robot_0_arm abpl_none)
    (holding robot_1_arm abpl_none)
    (abpl_attached_to_clean leg_0_hole)
    (abpl_attached_to_clean leg_1_hole)
    (abpl_attached_to_clean leg_2_hole)
    (abpl_attached_to_clean leg_3_hole)
    (abpl_free)
    (= (total-cost) 0))
  (:goal (and (not (upside_down table_top)) (abpl_free)))
  (:metric minimize (total-cost))
)
