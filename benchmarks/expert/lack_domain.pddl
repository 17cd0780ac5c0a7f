; A PDDL expert's hand encoding of the Lack task (issue #12): what `abplc --emit pddl`
; is measured against (benchmarks/pddl.py). Holes are bound per table by a static
; relation, the flip names no legs and no robots, a filled hole is its own fact.
; Problems for k tables: benchmarks/expert/lack.py.
(define (domain lack-expert)
  (:requirements :strips :typing)
  (:types robot leg table hole)
  (:predicates
    (hand_empty ?r - robot)
    (holding ?r - robot ?l - leg)
    (loose ?l - leg)
    (hole_of ?h - hole ?t - table)
    (holes ?t - table ?h0 - hole ?h1 - hole ?h2 - hole ?h3 - hole)
    (free ?h - hole)
    (filled ?h - hole)
    (leg_in ?l - leg ?h - hole)
    (upside_down ?t - table)
    (upright ?t - table))
  (:action pick_up_leg
    :parameters (?r - robot ?l - leg)
    :precondition (and (hand_empty ?r) (loose ?l))
    :effect (and (holding ?r ?l) (not (hand_empty ?r)) (not (loose ?l))))
  (:action attach_leg_to_top
    :parameters (?r - robot ?l - leg ?h - hole)
    :precondition (and (holding ?r ?l) (free ?h))
    :effect (and (not (holding ?r ?l)) (hand_empty ?r) (not (free ?h)) (filled ?h) (leg_in ?l ?h)))
  (:action flip_table
    :parameters (?t - table ?h0 - hole ?h1 - hole ?h2 - hole ?h3 - hole)
    :precondition (and (holes ?t ?h0 ?h1 ?h2 ?h3) (upside_down ?t)
                       (filled ?h0) (filled ?h1) (filled ?h2) (filled ?h3))
    :effect (and (not (upside_down ?t)) (upright ?t)))
)
