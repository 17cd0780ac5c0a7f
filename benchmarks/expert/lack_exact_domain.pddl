; An expert-style hand encoding of exactly the Lack blueprint's semantics (issue #12), for
; comparison with lack_domain.pddl: in the blueprint two robots may pick up the same leg
; (pick_up_leg only asks that the leg's hole is unattached), so a leg may be attached twice,
; and the attachment replaces the leg's old one; the flip needs four distinct legs, one in
; each hole of the table. Holes are bound per table; robots are not parameters of the flip;
; `nowhere` is the spot of a leg not attached (the blueprint's None).
; Problems for k tables: benchmarks/expert/lack.py (exact_problem).
(define (domain lack-exact)
  (:requirements :strips :typing)
  (:types robot leg table spot)
  (:predicates
    (hand_empty ?r - robot)
    (holding ?r - robot ?l - leg)
    (leg_at ?l - leg ?s - spot)
    (holes ?t - table ?h0 - spot ?h1 - spot ?h2 - spot ?h3 - spot)
    (free ?h - spot)
    (unattached ?l - leg)
    (upside_down ?t - table)
    (upright ?t - table))
  (:action pick_up_leg
    :parameters (?r - robot ?l - leg)
    :precondition (and (hand_empty ?r) (unattached ?l))
    :effect (and (holding ?r ?l) (not (hand_empty ?r))))
  (:action attach_leg_to_top
    :parameters (?r - robot ?l - leg ?h - spot ?old - spot)
    :precondition (and (holding ?r ?l) (free ?h) (leg_at ?l ?old))
    :effect (and (not (holding ?r ?l)) (hand_empty ?r) (not (free ?h)) (not (unattached ?l))
                 (not (leg_at ?l ?old)) (leg_at ?l ?h)))
  (:action flip_table
    :parameters (?t - table ?h0 - spot ?h1 - spot ?h2 - spot ?h3 - spot ?l0 - leg ?l1 - leg ?l2 - leg ?l3 - leg)
    :precondition (and (holes ?t ?h0 ?h1 ?h2 ?h3) (upside_down ?t)
                       (leg_at ?l0 ?h0) (leg_at ?l1 ?h1) (leg_at ?l2 ?h2) (leg_at ?l3 ?h3))
    :effect (and (not (upside_down ?t)) (upright ?t)))
)
