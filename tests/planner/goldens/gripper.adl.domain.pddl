(define (domain gripper)
  (:requirements :strips :typing :negative-preconditions :equality :action-costs)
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
    (abpl_drop_args ?b - object)
    (abpl_free)
    (at ?o - object ?v - object)
    (grp_gripper ?p - object ?m - object)
    (holding ?o - object ?v - object))
  (:functions (total-cost) - number)
  (:action abpl_finish_drop
    :parameters (?b - ball ?room - room ?b_at - object)
    :precondition (and (abpl_drop_args ?b) (at robby ?room) (at ?b ?b_at))
    :effect (and (not (at ?b ?b_at)) (at ?b ?room) (not (abpl_drop_args ?b)) (abpl_free)))
  (:action drop
    :parameters (?b - ball ?r_gripper_0 - gripper)
    :precondition (and (abpl_free) (grp_gripper robby ?r_gripper_0) (holding ?r_gripper_0 ?b))
    :effect (and (not (holding ?r_gripper_0 ?b)) (holding ?r_gripper_0 abpl_none) (not (abpl_free)) (abpl_drop_args ?b) (increase (total-cost) 1)))
  (:action move
    :parameters (?from - room ?to - room)
    :precondition (and (at robby ?from) (not (= ?from ?to)))
    :effect (and (not (at robby ?from)) (at robby ?to) (increase (total-cost) 1)))
  (:action pick
    :parameters (?b - ball ?room - room ?r_gripper_0 - gripper)
    :precondition (and (abpl_free) (grp_gripper robby ?r_gripper_0) (at robby ?room) (at ?b ?room) (holding ?r_gripper_0 abpl_none))
    :effect (and (not (at ?b ?room)) (at ?b abpl_none) (not (holding ?r_gripper_0 abpl_none)) (holding ?r_gripper_0 ?b) (increase (total-cost) 1)))
)
