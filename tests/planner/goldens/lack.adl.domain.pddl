(define (domain blueprint)
  (:requirements :strips :typing :negative-preconditions :equality :existential-preconditions)
  (:types
    abpl_none_t - object
    attachmentspot - object
    leg - object
    robot - object
    robot_arm - object
    tabletop - object)
  (:constants
    abpl_none - abpl_none_t)
  (:predicates
    (attached_to ?o - object ?v - object)
    (grp_hole ?p - object ?m - object)
    (holding ?o - object ?v - object)
    (sub_arm ?p - object ?c - object)
    (sub_hole ?p - object ?c - object)
    (top_leg ?m - object)
    (top_robot ?m - object)
    (upside_down ?o - object))
  (:action attach_leg_to_top
    :parameters (?robot - robot ?leg - leg ?table_top - tabletop ?table_top_hole_0 - attachmentspot ?robot_arm - robot_arm ?leg_hole - attachmentspot ?leg_hole_attached_to - object)
    :precondition (and (grp_hole ?table_top ?table_top_hole_0) (sub_arm ?robot ?robot_arm) (holding ?robot_arm ?leg) (attached_to ?table_top_hole_0 abpl_none) (sub_hole ?leg ?leg_hole) (attached_to ?leg_hole ?leg_hole_attached_to))
    :effect (and (not (holding ?robot_arm ?leg)) (holding ?robot_arm abpl_none) (not (attached_to ?table_top_hole_0 abpl_none)) (attached_to ?table_top_hole_0 ?leg_hole) (not (attached_to ?leg_hole ?leg_hole_attached_to)) (attached_to ?leg_hole ?table_top_hole_0)))
  (:action flip_table
    :parameters (?robot0 - robot ?robot1 - robot ?leg0 - leg ?leg1 - leg ?leg2 - leg ?leg3 - leg ?table_top - tabletop ?table_top_hole_1 - attachmentspot ?table_top_hole_0 - attachmentspot ?table_top_hole_2 - attachmentspot ?table_top_hole_3 - attachmentspot)
    :precondition (exists (?leg2_hole - attachmentspot ?leg3_hole - attachmentspot ?leg0_hole - attachmentspot ?leg1_hole - attachmentspot) (and (grp_hole ?table_top ?table_top_hole_1) (grp_hole ?table_top ?table_top_hole_0) (grp_hole ?table_top ?table_top_hole_2) (grp_hole ?table_top ?table_top_hole_3) (not (= ?robot0 ?robot1)) (not (= ?leg0 ?leg1)) (not (= ?leg0 ?leg2)) (not (= ?leg0 ?leg3)) (not (= ?leg1 ?leg2)) (not (= ?leg1 ?leg3)) (not (= ?leg2 ?leg3)) (not (= ?table_top_hole_1 ?table_top_hole_0)) (not (= ?table_top_hole_1 ?table_top_hole_2)) (not (= ?table_top_hole_1 ?table_top_hole_3)) (not (= ?table_top_hole_0 ?table_top_hole_2)) (not (= ?table_top_hole_0 ?table_top_hole_3)) (not (= ?table_top_hole_2 ?table_top_hole_3)) (sub_hole ?leg2 ?leg2_hole) (attached_to ?leg2_hole ?table_top_hole_1) (sub_hole ?leg3 ?leg3_hole) (attached_to ?leg3_hole ?table_top_hole_0) (sub_hole ?leg0 ?leg0_hole) (attached_to ?leg0_hole ?table_top_hole_2) (sub_hole ?leg1 ?leg1_hole) (attached_to ?leg1_hole ?table_top_hole_3) (upside_down ?table_top)))
    :effect (and (not (upside_down ?table_top))))
  (:action pick_up_leg
    :parameters (?robot - robot ?leg - leg ?robot_arm - robot_arm)
    :precondition (exists (?leg_hole - attachmentspot) (and (sub_arm ?robot ?robot_arm) (holding ?robot_arm abpl_none) (sub_hole ?leg ?leg_hole) (attached_to ?leg_hole abpl_none)))
    :effect (and (not (holding ?robot_arm abpl_none)) (holding ?robot_arm ?leg)))
)
