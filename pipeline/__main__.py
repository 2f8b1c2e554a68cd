from pipeline.cli import main

if __name__ == "__main__":  # a spawned process (a Dask worker) imports this module without running the CLI
    main()
