(define (domain blueprint)
  (:requirements :strips :typing :negative-preconditions :existential-preconditions :derived-predicates)
  (:types
    abpl_none_t - object
    attachmentspot - object
    leg - object
    robot - object
    robot_arm - object
    tabletop - object)
  (:constants
    abpl_none - abpl_none_t
    table_top - tabletop
    table_top_hole_0 - attachmentspot
    table_top_hole_1 - attachmentspot
    table_top_hole_2 - attachmentspot
    table_top_hole_3 - attachmentspot)
  (:predicates
    (abpl_flip_table_part0)
    (abpl_flip_table_part1)
    (abpl_flip_table_part2)
    (abpl_flip_table_part3)
    (attached_to ?o - object ?v - object)
    (grp_hole ?p - object ?m - object)
    (holding ?o - object ?v - object)
    (sub_arm ?p - object ?c - object)
    (sub_hole ?p - object ?c - object)
    (subof_arm_robot ?c - object)
    (subof_hole_leg ?c - object)
    (top_leg ?m - object)
    (top_robot ?m - object)
    (upside_down ?o - object))
  (:derived (abpl_flip_table_part0)
    (exists (?leg2_hole - attachmentspot) (and (subof_hole_leg ?leg2_hole) (attached_to ?leg2_hole table_top_hole_1))))
  (:derived (abpl_flip_table_part1)
    (exists (?leg3_hole - attachmentspot) (and (subof_hole_leg ?leg3_hole) (attached_to ?leg3_hole table_top_hole_0))))
  (:derived (abpl_flip_table_part2)
    (exists (?leg0_hole - attachmentspot) (and (subof_hole_leg ?leg0_hole) (attached_to ?leg0_hole table_top_hole_2))))
  (:derived (abpl_flip_table_part3)
    (exists (?leg1_hole - attachmentspot) (and (subof_hole_leg ?leg1_hole) (attached_to ?leg1_hole table_top_hole_3))))
  (:action attach_leg_to_top
    :parameters (?leg - leg ?table_top_hole_0 - attachmentspot ?robot_arm - robot_arm ?leg_hole - attachmentspot ?leg_hole_attached_to - object)
    :precondition (and (grp_hole table_top ?table_top_hole_0) (subof_arm_robot ?robot_arm) (holding ?robot_arm ?leg) (attached_to ?table_top_hole_0 abpl_none) (sub_hole ?leg ?leg_hole) (attached_to ?leg_hole ?leg_hole_attached_to))
    :effect (and (not (holding ?robot_arm ?leg)) (holding ?robot_arm abpl_none) (not (attached_to ?table_top_hole_0 abpl_none)) (attached_to ?table_top_hole_0 ?leg_hole) (not (attached_to ?leg_hole ?leg_hole_attached_to)) (attached_to ?leg_hole ?table_top_hole_0)))
  (:action flip_table
    :parameters ()
    :precondition (and (upside_down table_top) (abpl_flip_table_part0) (abpl_flip_table_part1) (abpl_flip_table_part2) (abpl_flip_table_part3))
    :effect (and (not (upside_down table_top))))
  (:action pick_up_leg
    :parameters (?leg - leg ?robot_arm - robot_arm)
    :precondition (exists (?leg_hole - attachmentspot) (and (subof_arm_robot ?robot_arm) (holding ?robot_arm abpl_none) (sub_hole ?leg ?leg_hole) (attached_to ?leg_hole abpl_none)))
    :effect (and (not (holding ?robot_arm abpl_none)) (holding ?robot_arm ?leg)))
)
