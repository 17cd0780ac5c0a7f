(define (domain gripper)
  (:requirements :strips :typing)
  (:types
    abpl_none_t - object
    ball - object
    carrier - object
    gripper - object
    room - object)
  (:constants
    abpl_none - abpl_none_t
    robby - carrier)
  (:predicates
    (at ?o - object ?v - object)
    (grp_gripper ?p - object ?m - object)
    (holding ?o - object ?v - object)
    (ne ?a - object ?b - object)
    (top_ball ?m - object))
  (:action drop
    :parameters (?b - ball ?room - room ?r_gripper_0 - gripper ?b_at - object)
    :precondition (and (grp_gripper robby ?r_gripper_0) (at robby ?room) (holding ?r_gripper_0 ?b) (at ?b ?b_at))
    :effect (and (not (holding ?r_gripper_0 ?b)) (holding ?r_gripper_0 abpl_none) (not (at ?b ?b_at)) (at ?b ?room)))
  (:action move
    :parameters (?from - room ?to - room)
    :precondition (and (at robby ?from) (ne ?from ?to))
    :effect (and (not (at robby ?from)) (at robby ?to)))
  (:action pick
    :parameters (?b - ball ?room - room ?r_gripper_0 - gripper)
    :precondition (and (grp_gripper robby ?r_gripper_0) (at robby ?room) (at ?b ?room) (holding ?r_gripper_0 abpl_none))
    :effect (and (not (at ?b ?room)) (at ?b abpl_none) (not (holding ?r_gripper_0 abpl_none)) (holding ?r_gripper_0 ?b)))
)
