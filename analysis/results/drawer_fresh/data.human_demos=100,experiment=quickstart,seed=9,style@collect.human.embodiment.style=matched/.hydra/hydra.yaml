hydra:
  run:
    dir: outputs/run/${task.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${hydra.job.config_name}
    subdir: ${mtpi.job_dir:${hydra.sweeper.params},${hydra.overrides.task}}
  launcher:
    _target_: hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher
    n_jobs: 2
    backend: null
    prefer: processes
    require: null
    verbose: 0
    timeout: null
    pre_dispatch: 2*n_jobs
    batch_size: auto
    temp_folder: null
    max_nbytes: null
    mmap_mode: r
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params:
      experiment: quickstart
      data.human_demos: 0,100
      seed: 5,6,7,8,9
      style@collect.human.embodiment.style: matched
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
    - hydra.launcher.n_jobs=2
    - hydra/launcher=joblib
    task:
    - experiment=quickstart
    - data.human_demos=100
    - seed=9
    - style@collect.human.embodiment.style=matched
  job:
    name: run
    chdir: false
    override_dirname: data.human_demos=100,experiment=quickstart,seed=9,style@collect.human.embodiment.style=matched
    id: run_9
    num: 9
    config_name: drawer_fresh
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
    cwd: /work/campaigns/drawer_fresh-ee4912bc51
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/campaigns/drawer_fresh-ee4912bc51/conf
      schema: file
      provider: main
    - path: /work/campaigns/drawer_fresh-ee4912bc51/sweeps
      schema: file
      provider: command-line
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/campaigns/drawer_fresh-ee4912bc51/multirun/drawer_fresh/data.human_demos=100,experiment=quickstart,seed=9,style@collect.human.embodiment.style=matched
    choices:
      experiment: quickstart
      perturb@evaluate.perturb: none
      control@evaluate.control: topdown
      embodiment@collect.human.embodiment: human
      style@collect.human.embodiment.style: matched
      embodiment@collect.robot.embodiment: robot
      style@collect.robot.embodiment.style: robot
      logger: jsonl
      loss: diffusion
      encoder: small_cnn
      policy: mtpi
      policy_schema@policy: mtpi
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
      hydra/launcher: joblib
      hydra/output: default
  verbose: false
