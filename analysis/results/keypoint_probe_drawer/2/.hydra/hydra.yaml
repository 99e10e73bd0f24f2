hydra:
  run:
    dir: outputs/train/${task.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: /work/main/multirun/keypoint_probe_drawer
    subdir: ${hydra.job.num}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.sweep.dir=/work/main/multirun/keypoint_probe_drawer
    - hydra.mode=MULTIRUN
    task:
    - experiment=quickstart
    - task=drawer
    - data.robot_path=/work/main/data/cache/drawer/robot_27x_seed0_3db460c8
    - data.human_path=/work/main/data/probe/drawer_human_palm
    - retarget=on
    - data.robot_demos=17
    - data.human_demos=92
    - data.val_demos=10
    - data.val_samples=512
    - trainer.steps=1
    - trainer.warmup_steps=1
    - trainer.val_every=0
    - trainer.progress=False
  job:
    name: train
    chdir: false
    override_dirname: data.human_demos=92,data.human_path=/work/main/data/probe/drawer_human_palm,data.robot_demos=17,data.robot_path=/work/main/data/cache/drawer/robot_27x_seed0_3db460c8,data.val_demos=10,data.val_samples=512,experiment=quickstart,retarget=on,task=drawer,trainer.progress=False,trainer.steps=1,trainer.val_every=0,trainer.warmup_steps=1
    id: '2'
    num: 2
    config_name: train
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys: []
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/wt
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/wt/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/main/multirun/keypoint_probe_drawer/2
    choices:
      experiment: quickstart
      logger: jsonl
      loss: diffusion
      encoder: small_cnn
      policy: mtpi
      backbone: unet1d
      retarget: 'on'
      task: drawer
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
