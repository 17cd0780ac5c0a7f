(define (domain blueprint)
  (:requirements :strips :typing :negative-preconditions :existential-preconditions :action-costs)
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
    (abpl_attach_leg_to_top_args ?leg - object)
    (abpl_attached_to_at ?o - object ?v - object)
    (abpl_attached_to_clean ?o - object)
    (abpl_attached_to_pointed ?v - object)
    (abpl_attached_to_set ?o - object)
    (abpl_free)
    (attached_to ?o - object ?v - object)
    (grp_hole ?p - object ?m - object)
    (holding ?o - object ?v - object)
    (sub_hole ?p - object ?c - object)
    (subof_arm_robot ?c - object)
    (upside_down ?o - object))
  (:functions (total-cost) - number)
  (:action abpl_finish_attach_leg_to_top
    :parameters (?leg - leg ?table_top_hole_0 - attachmentspot ?leg_hole - attachmentspot)
    :precondition (and (abpl_attach_leg_to_top_args ?leg) (grp_hole table_top ?table_top_hole_0) (attached_to ?table_top_hole_0 abpl_none) (sub_hole ?leg ?leg_hole) (abpl_attached_to_clean ?leg_hole))
    :effect (and (not (attached_to ?table_top_hole_0 abpl_none)) (not (abpl_attached_to_clean ?leg_hole)) (abpl_attached_to_set ?leg_hole) (abpl_attached_to_at ?leg_hole ?table_top_hole_0) (abpl_attached_to_pointed ?table_top_hole_0) (not (abpl_attach_leg_to_top_args ?leg)) (abpl_free)))
  (:action abpl_unlink_attached_to
    :parameters (?x - attachmentspot ?v - object)
    :precondition (and (abpl_attached_to_at ?x ?v) (abpl_attached_to_pointed ?v))
    :effect (and (not (abpl_attached_to_at ?x ?v)) (abpl_attached_to_clean ?x) (not (abpl_attached_to_pointed ?v))))
  (:action attach_leg_to_top
    :parameters (?leg - leg ?robot_arm - robot_arm)
    :precondition (and (abpl_free) (subof_arm_robot ?robot_arm) (holding ?robot_arm ?leg))
    :effect (and (not (holding ?robot_arm ?leg)) (holding ?robot_arm abpl_none) (not (abpl_free)) (abpl_attach_leg_to_top_args ?leg) (increase (total-cost) 1)))
  (:action flip_table
    :parameters ()
    :precondition (and (abpl_attached_to_pointed table_top_hole_1) (abpl_attached_to_pointed table_top_hole_0) (abpl_attached_to_pointed table_top_hole_2) (abpl_attached_to_pointed table_top_hole_3) (upside_down table_top))
    :effect (and (not (upside_down table_top)) (increase (total-cost) 1)))
  (:action pick_up_leg
    :parameters (?leg - leg ?robot_arm - robot_arm)
    :precondition (exists (?leg_hole - attachmentspot) (and (abpl_free) (subof_arm_robot ?robot_arm) (holding ?robot_arm abpl_none) (sub_hole ?leg ?leg_hole) (not (abpl_attached_to_set ?leg_hole))))
    :effect (and (not (holding ?robot_arm abpl_none)) (holding ?robot_arm ?leg) (increase (total-cost) 1)))
)
