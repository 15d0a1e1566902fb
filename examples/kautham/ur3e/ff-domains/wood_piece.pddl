; the wood piece from where the problem puts it to a spot nearer the arm.
(define (problem wood_piece)
  (:domain desk)
  (:objects ur3e - robot wood - obstacle far near - location)
  (:init (handEmpty) (in wood far))
  (:goal (in wood near)))
