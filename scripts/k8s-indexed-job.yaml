# A drillsweep sweep as a Kubernetes indexed Job: completion index K of N
# runs shard K/N. drillsweep reads JOB_COMPLETION_INDEX (set by Kubernetes)
# and DRILLSWEEP_SHARD_COUNT (set below to the Job's completions). Each pod
# writes results/<name>/shard-K-of-N on a shared volume; merge afterwards:
#   drillsweep merge results/regime-map-shale/shard-*-of-8 --out results/regime-map-shale/merged
apiVersion: batch/v1
kind: Job
metadata:
  name: drillsweep-regime-map
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 16
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: drillsweep
          image: drillsweep:latest   # an image with the drillsweep binary and the sweeps/ folder
          workingDir: /work
          # Default output: results/regime-map-shale/shard-K-of-8 under workingDir.
          command: ["drillsweep", "run", "sweeps/regime-map-shale.toml", "--resume", "--quiet", "--no-plot"]
          env:
            - name: DRILLSWEEP_SHARD_COUNT
              value: "8"
          resources:
            requests: { cpu: "2", memory: "512Mi" }
          volumeMounts:
            - { name: results, mountPath: /work/results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: drillsweep-results }
