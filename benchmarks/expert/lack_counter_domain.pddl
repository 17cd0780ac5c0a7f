; An exact encoding of the Lack blueprint's semantics (issue #12) as small as an exact one can be
; made without an old-value parameter: what a compilation backed by a bounded-rewrite analysis
; could emit (none does). As in the blueprint, two robots may pick up the same leg and attach it
; twice; the second attachment moves the leg's hole, and the hole it left is no longer filled.
; Instead of the leg's current hole (whose old value a re-attachment would have to delete, by a
; parameter or a universal effect), each leg counts its attachments (`cnt`, at most one per
; robot: a robot holds the leg from a pick-up while the leg is loose until it attaches it) and
; each table hole records which leg it got and as that leg's how-manieth attachment (`owner`,
; `stamp`); a hole is filled when its stamp is its leg's current count (a derived predicate).
; Problems for k tables: benchmarks/expert/lack.py K --counter (counts 0..r for r robots).
(define (domain lack-counter)
  (:requirements :strips :typing :existential-preconditions :derived-predicates)
  (:types robot leg table spot count)
  (:predicates
    (hand_empty ?r - robot)
    (holding ?r - robot ?l - leg)
    (unattached ?l - leg)
    (free ?h - spot)
    (holes ?t - table ?h0 - spot ?h1 - spot ?h2 - spot ?h3 - spot)
    (cnt ?l - leg ?n - count)
    (next ?n - count ?m - count)
    (owner ?h - spot ?l - leg)
    (stamp ?h - spot ?n - count)
    (filled ?h - spot)
    (upside_down ?t - table)
    (upright ?t - table))
  (:derived (filled ?h - spot) (exists (?l - leg ?n - count) (and (owner ?h ?l) (stamp ?h ?n) (cnt ?l ?n))))
  (:action pick_up_leg
    :parameters (?r - robot ?l - leg)
    :precondition (and (hand_empty ?r) (unattached ?l))
    :effect (and (holding ?r ?l) (not (hand_empty ?r))))
  (:action attach_leg_to_top
    :parameters (?r - robot ?l - leg ?h - spot ?n - count ?m - count)
    :precondition (and (holding ?r ?l) (free ?h) (cnt ?l ?n) (next ?n ?m))
    :effect (and (not (holding ?r ?l)) (hand_empty ?r) (not (free ?h)) (not (unattached ?l))
                 (not (cnt ?l ?n)) (cnt ?l ?m) (owner ?h ?l) (stamp ?h ?m)))
  (:action flip_table
    :parameters (?t - table ?h0 - spot ?h1 - spot ?h2 - spot ?h3 - spot)
    :precondition (and (holes ?t ?h0 ?h1 ?h2 ?h3) (upside_down ?t)
                       (filled ?h0) (filled ?h1) (filled ?h2) (filled ?h3))
    :effect (and (not (upside_down ?t)) (upright ?t)))
)
