(define (domain gripper)
  (:requirements :strips :typing :negative-preconditions :equality :existential-preconditions)
  (:types
    abpl_none_t - object
    ball - object
    carrier - object
    gripper - object
    room - object)
  (:constants
    abpl_none - abpl_none_t)
  (:predicates
    (at ?o - object ?v - object)
    (grp_gripper ?p - object ?m - object)
    (holding ?o - object ?v - object)
    (top_ball ?m - object))
  (:action drop
    :parameters (?r - carrier ?b - ball ?room - room ?r_gripper_0 - gripper ?b_at - object)
    :precondition (and (grp_gripper ?r ?r_gripper_0) (at ?r ?room) (holding ?r_gripper_0 ?b) (at ?b ?b_at))
    :effect (and (not (holding ?r_gripper_0 ?b)) (holding ?r_gripper_0 abpl_none) (not (at ?b ?b_at)) (at ?b ?room)))
  (:action move
    :parameters (?r - carrier ?from - room ?to - room)
    :precondition (and (at ?r ?from) (not (= ?from ?to)))
    :effect (and (not (at ?r ?from)) (at ?r ?to)))
  (:action pick
    :parameters (?r - carrier ?b - ball ?room - room ?r_gripper_0 - gripper)
    :precondition (and (grp_gripper ?r ?r_gripper_0) (at ?r ?room) (at ?b ?room) (holding ?r_gripper_0 abpl_none))
    :effect (and (not (at ?b ?room)) (at ?b abpl_none) (not (holding ?r_gripper_0 abpl_none)) (holding ?r_gripper_0 ?b)))
)
