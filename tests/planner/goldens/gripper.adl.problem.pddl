(define (problem gripper-problem)
  (:domain gripper)
  (:objects
    room_a - room
    room_b - room
    robby_gripper_0 - gripper
    robby_gripper_1 - gripper
    ball_0 - ball
    ball_1 - ball
    ball_2 - ball
    ball_3 - ball)
  (:init
    (grp_gripper robby robby_gripper_0)
    (grp_gripper robby robby_gripper_1)
    (at robby room_a)
    (holding robby_gripper_0 abpl_none)
    (holding robby_gripper_1 abpl_none)
    (at ball_0 room_a)
    (at ball_1 room_a)
    (at ball_2 room_a)
    (at ball_3 room_a)
    (abpl_free)
    (= (total-cost) 0))
  (:goal (and (at ball_0 room_b) (at ball_1 room_b) (at ball_2 room_b) (at ball_3 room_b) (abpl_free)))
  (:metric minimize (total-cost))
)
