;; Specification in PDDL of the Alfred domain
;; Intended to be used with Fast Downward which supports PDDL 2.2 level 1 plus the :action-costs requirement from PDDL 3.1.
;;
;; GraphThink's corrected copy of alfworld/data/alfred.pddl: it parses strictly (unified-planning 1.3) and
;; models portable containers. Every change is listed in alfred_fixed_CHANGES.md next to this file.

(define (domain alfred)
 (:requirements
    :adl
    :action-costs
    :typing
 )
 (:types
  agent
  location
  receptacle
  obj
  rtype
  otype
  )

 (:constants
    SinkBasinType BathtubBasinType MicrowaveType FridgeType - rtype
    KnifeType ButterKnifeType - otype
 )

 (:predicates
    (atLocation ?a - agent ?l - location)                     ; true if the agent is at the location
    (receptacleAtLocation ?r - receptacle ?l - location)      ; true if the receptacle is at the location (constant)
    (objectAtLocation ?o - obj ?l - location)                 ; true if the object is at the location
    (openable ?r - receptacle)                                ; true if a receptacle is openable
    (opened ?r - receptacle)                                  ; true if a receptacle is opened
    (inReceptacle ?o - obj ?r - receptacle)                   ; object ?o is in receptacle ?r
    (isReceptacleObject ?o - obj)                             ; true if the object can have things put inside it
    (inReceptacleObject ?innerObject - obj ?outerObject - obj) ; object ?innerObject is inside object ?outerObject
    (isReceptacleObjectFull ?o - obj)                         ; true if the receptacle object contains something
    (inAnyReceptacleObject ?o - obj)                          ; true if the object is inside some receptacle object
    (wasInReceptacle ?o - obj ?r - receptacle)                ; object ?o was or is in receptacle ?r now or some time in the past
    (checked ?x)                                              ; whether the thing has been looked at/inside/visited
    (examined ?l - location)                                  ; TODO
    (receptacleType ?r - receptacle ?t - rtype)               ; the type of receptacle (Cabinet vs Cabinet|01|2...)
    (canContain ?rt - rtype ?ot - otype)                      ; true if receptacle can hold object
    (canContainObject ?mt - otype ?ot - otype)                ; true if a portable container type can hold object
    (objectType ?o - obj ?t - otype)                          ; the type of object (Apple vs Apple|01|2...)
    (holds ?a - agent ?o - obj)                               ; object ?o is held by agent ?a
    (holdsAny ?a - agent)                                     ; agent ?a holds an object
    (holdsAnyReceptacleObject ?a - agent)                     ; agent ?a holds a receptacle object
    (full ?r - receptacle)                                    ; true if the receptacle has no remaining space
    (isClean ?o - obj)                                        ; true if the object has been clean in sink
    (cleanable ?o - obj)                                      ; true if the object can be placed in a sink
    (isHot ?o - obj)                                          ; true if the object has been heated up
    (heatable ?o - obj)                                       ; true if the object can be heated up in a microwave
    (isCool ?o - obj)                                         ; true if the object has been cooled
    (coolable ?o - obj)                                       ; true if the object can be cooled in the fridge
    (pickupable ?o - obj)                                     ; true if the object can be picked up
    (moveable ?o - obj)                                       ; true if the object can be moved
    (toggleable ?o - obj)                                     ; true if the object can be turned on/off
    (isOn ?o - obj)                                           ; true if the object is on
    (isToggled ?o - obj)                                      ; true if the object has been toggled
    (sliceable ?o - obj)                                      ; true if the object can be sliced
    (isSliced ?o - obj)                                       ; true if the object is sliced
    (sliceOf ?s - obj ?o - obj)                               ; ?s is one of the slices slicing ?o produces
 )

  (:functions
    (total-cost) - number
   )

;; All actions are specified such that the final arguments are the ones used
;; for performing actions in Unity.


(:action look
    :parameters (?a - agent ?l - location)
    :precondition
        (and
            (atLocation ?a ?l)
        )
    :effect
        (and
            (checked ?l)
        )
)

(:action inventory
    :parameters (?a - agent)
    :effect
        (and
            (checked ?a)
        )
)

(:action examineReceptacle
    :parameters (?a - agent ?r - receptacle)
    :precondition
        (and
            (exists (?l - location)
                (and
                    (atLocation ?a ?l)
                    (receptacleAtLocation ?r ?l)
                )
            )
        )
    :effect
        (and
            (checked ?r)
        )
)

(:action examineObject
    :parameters (?a - agent ?o - obj)
    :precondition
        (or
            (exists (?l - location ?r - receptacle)
                (and
                    (atLocation ?a ?l)
                    (receptacleAtLocation ?r ?l)
                    (inReceptacle ?o ?r)
                    (or (not (openable ?r)) (opened ?r))  ; receptacle is opened if it is openable.
              )
            )
            (holds ?a ?o)
        )
    :effect
        (and
            (checked ?o)
        )
)

;; agent goes to receptacle
 (:action GotoLocation
    :parameters (?a - agent ?lStart - location ?lEnd - location ?r - receptacle)
    :precondition (and
                    (atLocation ?a ?lStart)
                    (receptacleAtLocation ?r ?lEnd)
                  )
    :effect (and
                (not (atLocation ?a ?lStart))
                (atLocation ?a ?lEnd)
                (increase (total-cost) 1)
            )
 )

;; agent opens receptacle
 (:action OpenObject
    :parameters (?a - agent ?l - location ?r - receptacle)
    :precondition (and
            (openable ?r)
            (atLocation ?a ?l)
            (receptacleAtLocation ?r ?l)
            (not (opened ?r))
            )
    :effect (and
                (opened ?r)
                (checked ?r)
                (increase (total-cost) 1)
            )
 )
;; agent closes receptacle
 (:action CloseObject
    :parameters (?a - agent ?l - location ?r - receptacle)
    :precondition (and
            (openable ?r)
            (atLocation ?a ?l)
            (receptacleAtLocation ?r ?l)
            (opened ?r)
            )
    :effect (and
                (not (opened ?r))
                (increase (total-cost) 1)
            )

 )

 ;; agent picks up object from a receptacle
 (:action PickupObject
    :parameters (?a - agent ?l - location ?o - obj ?r - receptacle)
    :precondition
        (and
            (pickupable ?o)
            (atLocation ?a ?l)
            (receptacleAtLocation ?r ?l)
            (inReceptacle ?o ?r)
            (not (holdsAny ?a))  ; agent's hands are empty.
            (or (not (openable ?r)) (opened ?r))  ; receptacle is opened if it is openable.
            (not (isReceptacleObject ?o))          ; portable containers: PickupReceptacleObject
            (not (inAnyReceptacleObject ?o))       ; inside one: PickupObjectFromReceptacleObject
        )
    :effect
        (and
            (not (inReceptacle ?o ?r))
            (holds ?a ?o)
            (holdsAny ?a)
            (not (objectAtLocation ?o ?l))
            (increase (total-cost) 1)
        )
 )

;; agent picks up a receptacle object (empty or full: what is inside comes along)
 (:action PickupReceptacleObject
    :parameters (?a - agent ?l - location ?o - obj ?r - receptacle)
    :precondition
        (and
            (pickupable ?o)
            (isReceptacleObject ?o)
            (atLocation ?a ?l)
            (receptacleAtLocation ?r ?l)
            (inReceptacle ?o ?r)
            (not (holdsAny ?a))  ; agent's hands are empty.
            (or (not (openable ?r)) (opened ?r))  ; receptacle is opened if it is openable.
        )
    :effect
        (and
            (not (inReceptacle ?o ?r))
            (holds ?a ?o)
            (holdsAny ?a)
            (holdsAnyReceptacleObject ?a)
            (not (objectAtLocation ?o ?l))
            (forall (?i - obj)
                (when (inReceptacleObject ?i ?o)
                    (and (not (inReceptacle ?i ?r)) (not (objectAtLocation ?i ?l)))))
            (increase (total-cost) 1)
        )
 )

;; agent picks up object from a receptacle object (a portable container standing in ?r)
(:action PickupObjectFromReceptacleObject
   :parameters (?a - agent ?l - location ?o - obj ?outerR - obj ?r - receptacle)
   :precondition
       (and
           (atLocation ?a ?l)
           (receptacleAtLocation ?r ?l)
           (inReceptacle ?o ?r)
           (pickupable ?o)
           (not (holdsAny ?a))  ; agent's hands are empty.
           (or (not (openable ?r)) (opened ?r))  ; receptacle is opened if it is openable.
           (isReceptacleObject ?outerR)
           (inReceptacleObject ?o ?outerR)
       )
   :effect
       (and
           (not (inReceptacle ?o ?r))
           (holds ?a ?o)
           (holdsAny ?a)
           (not (objectAtLocation ?o ?l))
           (increase (total-cost) 1)
           (not (inReceptacleObject ?o ?outerR))
           (not (inAnyReceptacleObject ?o))
           (not (isReceptacleObjectFull ?outerR))
       )
)

;; agent puts down an object
 (:action PutObject
    :parameters (?a - agent ?l - location ?o - obj ?r - receptacle ?ot - otype ?rt - rtype)
    :precondition (and
            (holds ?a ?o)
            (not (isReceptacleObject ?o))          ; portable containers: PutReceptacleObject
            (atLocation ?a ?l)
            (receptacleAtLocation ?r ?l)
            (or (not (openable ?r)) (opened ?r))    ; receptacle is opened if it is openable
            (objectType ?o ?ot)
            (receptacleType ?r ?rt)
            (canContain ?rt ?ot)
            )
    :effect (and
                (inReceptacle ?o ?r)
                (wasInReceptacle ?o ?r)
                (objectAtLocation ?o ?l)
                (not (holds ?a ?o))
                (not (holdsAny ?a))
                (increase (total-cost) 1)
            )
 )

;; agent puts down a receptacle object (empty or full: what is inside comes along)
 (:action PutReceptacleObject
    :parameters (?a - agent ?l - location ?o - obj ?r - receptacle ?ot - otype ?rt - rtype)
    :precondition (and
            (holds ?a ?o)
            (isReceptacleObject ?o)
            (atLocation ?a ?l)
            (receptacleAtLocation ?r ?l)
            (or (not (openable ?r)) (opened ?r))    ; receptacle is opened if it is openable
            (objectType ?o ?ot)
            (receptacleType ?r ?rt)
            (canContain ?rt ?ot)
            )
    :effect (and
                (inReceptacle ?o ?r)
                (wasInReceptacle ?o ?r)
                (objectAtLocation ?o ?l)
                (not (holds ?a ?o))
                (not (holdsAny ?a))
                (not (holdsAnyReceptacleObject ?a))
                (forall (?i - obj)
                    (when (inReceptacleObject ?i ?o)
                        (and (inReceptacle ?i ?r) (objectAtLocation ?i ?l))))
                (increase (total-cost) 1)
            )
 )

;; agent puts down an object in a receptacle object (a portable container standing in ?outerR)
(:action PutObjectInReceptacleObject
   :parameters (?a - agent ?l - location ?ot - otype ?o - obj ?outerO - obj ?outerR - receptacle ?mt - otype)
   :precondition (and
           (atLocation ?a ?l)
           (objectAtLocation ?outerO ?l)
           (isReceptacleObject ?outerO)
           (not (isReceptacleObject ?o))
           (objectType ?o ?ot)
           (objectType ?outerO ?mt)
           (canContainObject ?mt ?ot)
           (holds ?a ?o)
           (inReceptacle ?outerO ?outerR)
           (receptacleAtLocation ?outerR ?l)
           (or (not (openable ?outerR)) (opened ?outerR))
           )
   :effect (and
               (inReceptacleObject ?o ?outerO)
               (inAnyReceptacleObject ?o)
               (inReceptacle ?o ?outerR)
               (not (holds ?a ?o))
               (not (holdsAny ?a))
               (objectAtLocation ?o ?l)
               (isReceptacleObjectFull ?outerO)
               (increase (total-cost) 1)
           )
)

;; agent cleans some object
 (:action CleanObject
    :parameters (?a - agent ?l - location ?r - receptacle ?o - obj)
    :precondition (and
            (cleanable ?o)
            (or
                (receptacleType ?r SinkBasinType)
                (receptacleType ?r BathtubBasinType)
            )
            (atLocation ?a ?l)
            (receptacleAtLocation ?r ?l)
            (holds ?a ?o)
            )
    :effect (and
                (increase (total-cost) 5)
                (isClean ?o)
            )
 )


;; agent heats-up some object
 (:action HeatObject
    :parameters (?a - agent ?l - location ?r - receptacle ?o - obj)
    :precondition (and
            (heatable ?o)
            (or
                (receptacleType ?r MicrowaveType)
            )
            (atLocation ?a ?l)
            (receptacleAtLocation ?r ?l)
            (holds ?a ?o)
            )
    :effect (and
                (increase (total-cost) 5)
                (isHot ?o)
            )
 )

;; agent cools some object
 (:action CoolObject
    :parameters (?a - agent ?l - location ?r - receptacle ?o - obj)
    :precondition (and
            (coolable ?o)
            (or
                (receptacleType ?r FridgeType)
            )
            (atLocation ?a ?l)
            (receptacleAtLocation ?r ?l)
            (holds ?a ?o)
            )
    :effect (and
                (increase (total-cost) 5)
                (isCool ?o)
            )
 )


;; agent toggle object (lamps stand at a location; they are in no receptacle)
 (:action ToggleObject
    :parameters (?a - agent ?l - location ?o - obj)
    :precondition (and
            (toggleable ?o)
            (atLocation ?a ?l)
            (objectAtLocation ?o ?l)
            )
    :effect (and
                (increase (total-cost) 5)
                (when (isOn ?o)
                    (not (isOn ?o)))
                (when (not (isOn ?o))
                    (isOn ?o))
                (isToggled ?o)
            )
 )


;; agent slices some object with a knife; the slices appear where the object was, in its state
 (:action SliceObject
    :parameters (?a - agent ?l - location ?co - obj ?ko - obj ?r - receptacle)
    :precondition
            (and
                (sliceable ?co)
                (or
                    (objectType ?ko KnifeType)
                    (objectType ?ko ButterKnifeType)
                )
                (atLocation ?a ?l)
                (objectAtLocation ?co ?l)
                (inReceptacle ?co ?r)
                (receptacleAtLocation ?r ?l)
                (or (not (openable ?r)) (opened ?r))
                (not (inAnyReceptacleObject ?co))   ; inside a portable container: SliceObjectInReceptacleObject
                (holds ?a ?ko)
            )
    :effect (and
                (increase (total-cost) 5)
                (isSliced ?co)
                (not (inReceptacle ?co ?r))
                (not (objectAtLocation ?co ?l))
                (forall (?s - obj)
                    (and
                        (when (sliceOf ?s ?co) (and (inReceptacle ?s ?r) (objectAtLocation ?s ?l)))
                        (when (and (sliceOf ?s ?co) (isHot ?co)) (isHot ?s))
                        (when (and (sliceOf ?s ?co) (isCool ?co)) (isCool ?s))
                        (when (and (sliceOf ?s ?co) (isClean ?co)) (isClean ?s))))
            )
 )

;; agent slices an object standing in a portable container ?m; the slices stay in ?m
 (:action SliceObjectInReceptacleObject
    :parameters (?a - agent ?l - location ?co - obj ?ko - obj ?m - obj ?r - receptacle)
    :precondition
            (and
                (sliceable ?co)
                (or
                    (objectType ?ko KnifeType)
                    (objectType ?ko ButterKnifeType)
                )
                (atLocation ?a ?l)
                (objectAtLocation ?co ?l)
                (inReceptacleObject ?co ?m)
                (inReceptacle ?co ?r)
                (receptacleAtLocation ?r ?l)
                (or (not (openable ?r)) (opened ?r))
                (holds ?a ?ko)
            )
    :effect (and
                (increase (total-cost) 5)
                (isSliced ?co)
                (not (inReceptacle ?co ?r))
                (not (objectAtLocation ?co ?l))
                (not (inReceptacleObject ?co ?m))
                (not (inAnyReceptacleObject ?co))
                (forall (?s - obj)
                    (and
                        (when (sliceOf ?s ?co) (and (inReceptacle ?s ?r) (objectAtLocation ?s ?l)
                                                    (inReceptacleObject ?s ?m) (inAnyReceptacleObject ?s)))
                        (when (and (sliceOf ?s ?co) (isHot ?co)) (isHot ?s))
                        (when (and (sliceOf ?s ?co) (isCool ?co)) (isCool ?s))
                        (when (and (sliceOf ?s ?co) (isClean ?co)) (isClean ?s))))
            )
 )


(:action help
    :parameters (?a - agent)
    :effect
        (and
            (checked ?a)
        )
)

)
