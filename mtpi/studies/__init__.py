"""The project's own studies: the questions mtpi's investigation asked of its results, kept
apart from the framework every user needs (nothing below this layer imports it).

- ``push_trace``: where traced drawer pushes lose the door (``analysis/results/drawer_push_trace``).
- ``open_loop``: trained models' track error on held-out demos, by episode phase
  (``analysis/results/open_loop_drawer``).
- ``keypoint_probe``: a linear probe of robot vs human conditioning keypoints, per training job
  (``analysis/results/keypoint_probe_drawer``).
- ``along_training``: every kept checkpoint of a run evaluated on the same scenes.
- ``seed_factors``: what separates the seeds that solve a behaviour from those that do not.
- ``after_grasp``: what happens once the item is grasped (``analysis/results/heatmap_after_grasp``).
- ``eval_pairs``: the same models evaluated again under another setting, scene by scene
  (``analysis/results/drawer_dev_reach``).
- ``shared_trainings``: which jobs of a record trained exactly as another record's did
  (``analysis/results/drawer_final_shared``).
- ``still_stop``: what an early stop for a still arm would cost, from evaluations without it.
- ``demonstrators``: every difference between the robot's and the hand's demonstrations, measured
  on the bodies (generates ``docs/demonstrators.md``).

Each is ``python -m mtpi.studies.NAME --help``; docs/studies.md says what each answered.
"""
